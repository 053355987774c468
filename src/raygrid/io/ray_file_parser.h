// Internal to the .ray reader: parses one file of an include tree. Each file has its own
// numbering of materials, textures, vertices and sub-scenes; this class maps them to the scene's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "raygrid/io/image_io.h"
#include "raygrid/io/ray_lexer.h"
#include "raygrid/io/ray_reader.h"
#include "raygrid/io/scene_error.h"
#include "raygrid/io/shape_transform.h"
#include "raygrid/scene/scene_desc.h"

namespace raygrid {

// Geometry of one file in that file's own space (its groups applied), material indices already
// in the scene's numbering; an instance places a copy under the instancing group.
struct RayGeometry {
  SceneVector<TriangleDesc> triangles;
  SceneVector<SphereDesc> spheres;
  std::vector<PlaneDesc> planes;
};

// What all files of one include tree share.
struct RayReadState {
  Dialect forced = Dialect::Auto;
  bool lenient = false;  // unknown commands: warnings, not errors
  // The first file of the tree whose #material showed its dialect, for a top file without one.
  std::optional<Dialect> shown;
  std::string shownNote;
  SceneDesc* scene = nullptr;                            // materials, textures, lights, warnings go here
  std::vector<std::string> openFiles;                    // canonical paths, outermost first: cycle check
  std::vector<std::string> openNames;                    // the same files as named to the user
  std::vector<SourceLocation> includedFrom;              // the #ray_file commands, outermost first
  std::unordered_map<std::string, int> textureByPath;    // one load per image file
  std::uint64_t textureBytesLeft = kTextureBudgetBytes;  // what every texture of the scene may still take
  std::size_t instancedBytes = 0;                        // of the copies #ray_file_instance made, in every file
  std::unordered_set<std::string> warnedOnce;            // keys of warnings given once per scene
};

// Whether a token is meant as a number (it may still be malformed): the first token that is not
// ends a material's numbers and is its name.
bool looksNumeric(std::string_view token);

// Includes nest at most this deep: each level is a parser on the stack, and no scene needs more.
constexpr std::size_t kMaxIncludeDepth = 100;
// Instances may copy at most this many bytes of primitives into a scene, in all: nine files of
// 1.4 KB, each instancing the last ten times, would otherwise ask for 10^9 spheres.
constexpr std::size_t kMaxInstancedBytes = std::size_t(1) << 30;

class RayFileParser {
 public:
  // inherited: the including file's dialect (Auto for the top file, which takes the first
  // dialect its tree shows, else JHU).
  // source: the file's text, read by the caller (readRegularFile).
  RayFileParser(RayReadState& state, std::string path, std::string source, Dialect inherited, bool topLevel);
  // The same, reading path itself (readSource).
  RayFileParser(RayReadState& state, std::string path, Dialect inherited, bool topLevel);

  // A scene file's text (readRegularFile), or a SceneError naming it.
  static std::string readSource(const std::string& path);

  // Reads the whole file; throws SceneError.
  void parse();

  RayGeometry& geometry() { return m_geometry; }
  Dialect dialect() const { return m_dialect; }
  const std::string& dialectNote() const { return m_dialectNote; }
  std::size_t vertexCount() const { return m_vertices.size(); }  // #vertex commands of this file

 private:
  using Handler = void (RayFileParser::*)(const RayCommand&);
  using CommandTable = std::unordered_map<std::string_view, Handler>;
  struct Frame {
    ShapeTransform transform;
    std::int64_t line = 0;  // where the group began, for the unclosed-group warning
  };
  struct DeclaredCount {
    bool given = false;
    long long value = 0;
    SourceLocation where;
  };

  void rejectOtherFormats();
  void chooseDialect();
  void settleGuessedDialect();
  void finish();
  static const CommandTable& commandTable();
  static Handler handlerFor(std::string_view keyword);
  // Every command the reader knows (read or deliberately ignored), for suggestions.
  static std::vector<std::string> knownCommands();

  // Located diagnostics; the message is prefixed with the current command's keyword.
  [[noreturn]] void fail(const RayToken& at, const std::string& message) const;
  [[noreturn]] void failFile(const std::string& message) const;
  void warn(const RayToken& at, const std::string& message);
  SourceLocation locate(const RayToken& at) const;

  // Whether the current command is the file's last (a file cut short ends in it).
  bool lastCommand() const { return m_lexer->atEnd(); }

  // Argument accessors. numbers() parses every argument of cmd as a finite number.
  const RayToken& keywordOf(const RayCommand& cmd) const { return m_tokens->at(cmd.keyword); }
  const RayToken& arg(const RayCommand& cmd, std::size_t i) const { return m_tokens->at(cmd.firstArg + i); }
  double number(const RayToken& t) const;
  int integer(const RayToken& t, double value, const char* what) const;
  const std::vector<double>& numbers(const RayCommand& cmd);
  [[noreturn]] void failCount(const RayCommand& cmd, const std::string& expected) const;
  void expectCount(const RayCommand& cmd, std::size_t count, const char* usage);
  int materialIndex(const RayCommand& cmd, double value);
  std::string resolvePath(const RayToken& t) const;
  const RayToken& singleWord(const RayCommand& cmd, const char* what);

  // Header commands (ray_header_commands.cpp).
  void onCamera(const RayCommand& cmd);
  void setCameraAngle(const RayToken& keyword, double ha);
  void onBackground(const RayCommand& cmd);
  void onAmbient(const RayCommand& cmd);
  void onCount(const RayCommand& cmd);
  void onLightDir(const RayCommand& cmd);
  void onLightPoint(const RayCommand& cmd);
  void onLightSpot(const RayCommand& cmd);
  void addLight(const RayCommand& cmd, LightDesc light);
  void readAttenuation(const RayCommand& cmd, const std::vector<double>& v, std::size_t i, LightDesc& light);
  void onTexture(const RayCommand& cmd);
  void onMaterial(const RayCommand& cmd);
  void onVertex(const RayCommand& cmd);
  void onRayFile(const RayCommand& cmd);
  // A mesh (.obj, .ply, .gltf, .glb, .stl) named by #ray_file (ray_mesh_file.cpp).
  static bool isMeshPath(std::string_view name);
  void onMeshFile(const RayCommand& cmd);

  // Scene commands (ray_scene_commands.cpp).
  void onSphere(const RayCommand& cmd);
  void onTriangle(const RayCommand& cmd);
  void onBox(const RayCommand& cmd);
  void onCylinder(const RayCommand& cmd);
  void onCone(const RayCommand& cmd);
  void onRoundSolid(const RayCommand& cmd, bool cone);
  void onPlane(const RayCommand& cmd);
  void onGroupBegin(const RayCommand& cmd);
  void onGroupEnd(const RayCommand& cmd);
  void onInstance(const RayCommand& cmd);
  void onJointBegin(const RayCommand& cmd);
  void onAnimationIgnored(const RayCommand& cmd);
  void onUnknown(const RayCommand& cmd);
  void addTriangles(const std::vector<TriangleDesc>& local);
  void warnAnimation(const RayCommand& cmd);

  RayReadState& m_state;
  SceneDesc& m_scene;
  std::string m_path;
  std::string m_dir;  // the folder relative paths in this file are taken from
  bool m_topLevel;
  Dialect m_inherited;
  Dialect m_dialect = Dialect::Jhu;
  bool m_dialectGuessed = false;  // no file so far showed the dialect: the camera's angle waits
  std::string m_dialectNote;

  std::string m_source;
  std::unique_ptr<RayLexer> m_lexer;
  const std::vector<RayToken>* m_tokens = nullptr;  // the current command's
  const RayCommand* m_current = nullptr;            // the command being read, for message prefixes
  std::vector<double> m_numbers;

  // This file's numbering, mapped to the scene's.
  std::vector<int> m_materials;
  std::vector<int> m_textures;
  std::vector<VertexDesc> m_vertices;
  std::vector<RayGeometry> m_rayFiles;
  int m_lightCount = 0;
  DeclaredCount m_lightNum, m_materialNum, m_textureNum, m_vertexNum, m_rayFileNum;

  std::vector<Frame> m_groups;  // m_groups[0] is the file's own space
  RayGeometry m_geometry;

  // The first camera, background and ambient win; these say where they came from.
  std::optional<SourceLocation> m_cameraAt, m_backgroundAt, m_ambientAt;
  // The camera that counts, whose angle is read again once the dialect is known.
  std::optional<RayToken> m_cameraKeyword;
  double m_cameraHa = 0;
};

}  // namespace raygrid
