// SceneDesc: the plain data every reader (.ray, NFF, OBJ) produces and World is built from.
// World-space throughout: readers apply group transforms and tessellate boxes, cylinders, cones.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "raygrid/math/vec3.h"
#include "raygrid/scene/bulk_allocator.h"
#include "raygrid/scene/texture_image.h"

namespace raygrid {

// Pinhole camera. halfAngle is the vertical half field of view in radians, already resolved
// from the file's convention (Princeton: ha is the half angle; JHU/UVA: ha is the full angle).
struct CameraDesc {
  Vec3 eye{0, 0, 0};
  Vec3 dir{0, 0, -1};
  Vec3 up{0, 1, 0};
  double halfAngle = 0.5;
  // NFF: the field of view spans the centres of the first and last pixel rows, not the edges.
  bool angleSpansPixelCentres = false;
  // Thin lens: 0 is a pinhole. Otherwise eye rays start on a disk of this radius around the eye,
  // perpendicular to dir, and meet on the plane of focus, focusDistance along dir (scene units).
  double lensRadius = 0;
  double focusDistance = 1;
};

enum class LightKind : std::uint8_t { Directional, Point, Spot };

struct LightDesc {
  LightKind kind = LightKind::Point;
  Color ambient{0, 0, 0};    // later-JHU forms: per-light ambient term (added as ambient·ka)
  Color diffuse{1, 1, 1};    // the light's colour for the diffuse term
  Color specular{1, 1, 1};   // the light's colour for the specular term
  Vec3 position{0, 0, 0};    // point and spot
  Vec3 direction{0, 0, -1};  // directional and spot: the direction the light travels (unit)
  double constantAtten = 1, linearAtten = 0, quadraticAtten = 0;  // colour / (ca + la d + qa d²)
  double spotCutoff = 3.14159265358979;                           // radians, half-angle of the cone
  double spotDropoff = 0;                                         // exponent of cos θ inside the cone
  double radius = 0;                                              // > 0: a spherical light giving soft shadows
};

struct MaterialDesc {
  std::string name;
  Color emissive{0, 0, 0};
  Color ambient{0.2, 0.2, 0.2};
  Color diffuse{0.8, 0.8, 0.8};
  Color specular{0.8, 0.8, 0.8};  // Phong highlight colour and mirror reflectance
  double shininess = 25.6;        // Phong exponent
  Color transmission{0, 0, 0};    // per-channel transmission of refracted light
  double ior = 1.0;
  int texture = -1;  // index into SceneDesc::textures, or -1
  double gloss = 0;  // glossy cone: tangent of its half-angle (0 = mirror)
  // false: `specular` shapes the Phong highlight only and spawns no mirror ray (OBJ illum 0–2,
  // where Ks is a highlight colour). hasReflection() includes it.
  bool specularReflects = true;
  // Reflection uses `specular` unless this says otherwise (NFF's Ks weights both).
  bool hasReflection() const { return specularReflects && maxComponent(specular) > 0; }
  bool hasTransmission() const { return maxComponent(transmission) > 0; }
};

struct TextureDesc {
  std::string path;    // as resolved (absolute or relative to the working directory)
  TextureImage image;  // linear texel values as stored in the file, in its precision
};

struct VertexDesc {
  Vec3 position;
  Vec3 normal;  // (0,0,0) means: use the face normal
  Vec2 uv;      // texture coordinates (s, t)
};

struct TriangleDesc {
  VertexDesc v[3];
  int material = -1;   // -1: the default material
  bool hasUv = false;  // texture coordinates were given
};

// A sphere, or an ellipsoid when the reader met it under a non-uniform transform:
// world = center + linear · (unit-sphere point · radius).
struct SphereDesc {
  Vec3 center;
  double radius = 1;
  int material = -1;
  bool ellipsoid = false;
  double linear[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // object-to-world linear part
};

// Facets around each NFF cone or cylinder unless a reader is asked otherwise: the one default of
// every option that sets it (io/nff_reader.h says why 64).
constexpr int kDefaultConeSegments = 64;

// An open cone or cylinder (no caps) from the base rim to the apex rim: NFF's `c` when it is read
// exactly rather than tessellated (LoadOptions::nffConeSegments 0).
struct ConeDesc {
  Vec3 base;
  double baseRadius = 1;
  Vec3 apex;
  double apexRadius = 1;
  int material = -1;
};

struct PlaneDesc {
  Vec3 point;
  Vec3 normal{0, 1, 0};  // unit
  int material = -1;
};

enum class Dialect : std::uint8_t { Auto, Princeton, Jhu };

struct SceneDesc {
  std::string sourcePath;
  Dialect dialect = Dialect::Jhu;  // as detected or forced
  // .ray: how the dialect was chosen, e.g. "dialect: jhu (detected from 18-number #material at
  // scene.ray:6)", for the front ends to print. Empty for other formats.
  std::string dialectNote;
  bool hasCamera = false;  // false: frame the bounding box
  CameraDesc camera;
  Color background{0, 0, 0};
  Color ambient{0, 0, 0};
  std::vector<LightDesc> lights;
  std::vector<MaterialDesc> materials;
  std::vector<TextureDesc> textures;
  SceneVector<TriangleDesc> triangles;
  SceneVector<SphereDesc> spheres;
  std::vector<ConeDesc> cones;
  std::vector<PlaneDesc> planes;
  std::vector<std::string> warnings;    // located messages, already formatted "file:line:col: warning: …"
  int imageWidth = 0, imageHeight = 0;  // a resolution the file asks for (NFF), 0 if none
};

// The default material, used for material index -1: ambient 0.2, diffuse 0.8, specular 0.8.
inline MaterialDesc defaultMaterial() { return MaterialDesc{}; }

}  // namespace raygrid
