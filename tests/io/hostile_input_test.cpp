// Hostile input through the raygrid command, each case under an address-space limit and a short
// timeout, so that a reader that blows up fails the test at once instead of swapping or hanging.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "ray_test_support.h"
#include "raygrid/io/image_io.h"

namespace raygrid::testing {
namespace {

// RAYGRID_TEST_BINARY runs the cases against another build (to see them fail on one without the
// defences).
const std::string kBinary = std::getenv("RAYGRID_TEST_BINARY") ? std::getenv("RAYGRID_TEST_BINARY") : RAYGRID_BINARY;

// AddressSanitizer reserves terabytes of shadow memory, so the address-space limit is left out
// in sanitizer builds (the timeout still holds).
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

struct Outcome {
  int status = -1;  // the exit status; 124 when the timeout killed it, -1 for a signal
  std::string err;  // stderr
};

// Runs raygrid with args inside dir under `prlimit --as` (MiB) and `timeout` (seconds).
Outcome runLimited(const ScratchDir& dir, const std::string& args, int memoryMiB = 1024, int seconds = 20) {
  const std::string errFile = (dir.path() / "stderr.txt").string();
  std::string limit = kSanitized ? "" : "prlimit --as=" + std::to_string(std::int64_t(memoryMiB) << 20) + " ";
  // The sanitizers run the readers some five times slower.
  const int timeout = kSanitized ? 5 * seconds : seconds;
  const std::string cmd = "cd '" + dir.path().string() + "' && " + limit + "timeout -s KILL " +
                          std::to_string(timeout) + " " + kBinary + " " + args + " >/dev/null 2>'" + errFile + "'";
  const int status = std::system(cmd.c_str());
  Outcome out;
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(errFile);
  std::stringstream ss;
  ss << f.rdbuf();
  out.err = ss.str();
  return out;
}

const std::string kSphere = "#shape_sphere -1 0 0 0 1\n";

TEST(HostileInput, TenThousandChainedIncludesAreRefusedByDepth) {
  ScratchDir dir;
  const int n = 10000;
  for (int i = 0; i < n; ++i) dir.write(fmt::format("c{}.ray", i), fmt::format("#ray_file c{}.ray\n", i + 1));
  dir.write(fmt::format("c{}.ray", n), kSphere);
  const Outcome o = runLimited(dir, "info c0.ray");
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("c100.ray:1:1: error: #ray_file: includes nest more than 100 deep (c0.ray -> ..."),
            std::string::npos)
      << o.err.substr(0, 2000);
  EXPECT_NE(o.err.find("c0.ray:1:1: note: included from here"), std::string::npos);
}

TEST(HostileInput, AnIncludeChainWithinTheLimitIsRead) {
  ScratchDir dir;
  for (int i = 0; i < 99; ++i)
    dir.write(fmt::format("c{}.ray", i), fmt::format("#ray_file c{}.ray\n#ray_file_instance 0\n", i + 1));
  dir.write("c99.ray", kSphere);
  const Outcome o = runLimited(dir, "info c0.ray");
  EXPECT_EQ(o.status, 0) << o.err;
}

TEST(HostileInput, AFifoSceneFailsAtOnceInEveryFormat) {
  ScratchDir dir;
  for (const char* name : {"f.ray", "f.nff", "f.obj", "f.nff.xz"}) {
    ASSERT_EQ(::mkfifo((dir.path() / name).c_str(), 0600), 0);
    const Outcome o = runLimited(dir, std::string("info ") + name, 1024, 10);
    EXPECT_EQ(o.status, 1) << name << ": " << o.err;
    EXPECT_NE(o.err.find("it is a fifo, not a regular file"), std::string::npos) << o.err;
  }
}

TEST(HostileInput, DeviceScenesAreRefusedNotRenderedEmpty) {
  ScratchDir dir;
  for (const char* device : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
    for (const char* ext : {".ray", ".nff", ".obj"}) {
      const std::string name = std::string("d") + ext;
      std::filesystem::remove(dir.path() / name);
      std::filesystem::create_symlink(device, dir.path() / name);
      const Outcome o = runLimited(dir, "render " + name + " --res 8 --spp 1 -q -o out.png", 1024, 10);
      EXPECT_EQ(o.status, 1) << device << " as " << name << ": " << o.err;
      EXPECT_NE(o.err.find("it is a character device, not a regular file"), std::string::npos) << o.err;
      EXPECT_FALSE(std::filesystem::exists(dir.path() / "out.png"));
    }
  }
}

TEST(HostileInput, IncludedFilesAndTexturesMustBeRegularFiles) {
  ScratchDir dir;
  ASSERT_EQ(::mkfifo((dir.path() / "pipe.ray").c_str(), 0600), 0);
  dir.write("inc.ray", "#ray_file pipe.ray\n" + kSphere);
  Outcome o = runLimited(dir, "info inc.ray", 1024, 10);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("inc.ray:1:1: error: #ray_file: cannot open 'pipe.ray'"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("fifo"), std::string::npos) << o.err;

  std::filesystem::create_symlink("/dev/zero", dir.path() / "zero.ppm");
  dir.write("tex.ray", "#texture zero.ppm\n" + kSphere);
  o = runLimited(dir, "info tex.ray", 1024, 10);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("tex.ray:1:1: error: #texture: cannot open texture 'zero.ppm'"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("character device"), std::string::npos) << o.err;
}

TEST(HostileInput, MaterialLibraryOrMapKdAtDevZeroIsAnErrorAtOnce) {
  ScratchDir dir;
  std::filesystem::create_symlink("/dev/zero", dir.path() / "zero.mtl");
  std::filesystem::create_symlink("/dev/zero", dir.path() / "zero.png");
  const std::string mesh = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl m\nf 1/1 2/1 3/1\n";
  dir.write("lib.obj", "mtllib zero.mtl\n" + mesh);
  Outcome o = runLimited(dir, "info lib.obj", 1024, 10);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("lib.obj: error: cannot open material library"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("character device"), std::string::npos) << o.err;

  dir.write("m.mtl", "newmtl m\nKd 1 1 1\nmap_Kd zero.png\n");
  dir.write("map.obj", "mtllib m.mtl\n" + mesh);
  o = runLimited(dir, "info map.obj", 1024, 10);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("map.obj: error: material 'm': map_Kd: cannot open image"), std::string::npos) << o.err;
}

TEST(HostileInput, ATwentyByteTextureHeaderAllocatesNothing) {
  ScratchDir dir;
  dir.write("big.ppm", "P6\n16384 16384\n255\n");
  dir.write("tex.ray", "#texture big.ppm\n" + kSphere);
  Outcome o = runLimited(dir, "info tex.ray", 512, 10);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("truncated PNM data: its 16384x16384 pixels need 805306368 bytes"), std::string::npos) << o.err;
  // Through an OBJ's map_Kd it is an error too, not an untextured render with exit 0.
  dir.write("m.mtl", "newmtl m\nmap_Kd big.ppm\n");
  dir.write("map.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  o = runLimited(dir, "info map.obj", 512, 10);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("truncated PNM data"), std::string::npos) << o.err;
}

TEST(HostileInput, ALexerHoldsTheSceneNotTheFilesTokens) {
  ScratchDir dir;
  // 64 MB of numbers before any command: 32 M tokens, once 1.4 GB of them.
  {
    std::ofstream f(dir.path() / "numbers.ray", std::ios::binary);
    const std::string chunk = [] {
      std::string c;
      for (int i = 0; i < 4096; ++i) c += "1 ";
      return c;
    }();
    for (int i = 0; i < (64 << 20) / int(chunk.size()); ++i) f << chunk;
  }
  Outcome o = runLimited(dir, "info numbers.ray", 400, 20);
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("numbers.ray:1:1: error: expected a #command"), std::string::npos) << o.err.substr(0, 500);
  // 128 MB of newlines, then a sphere: the line count costs no memory.
  {
    std::ofstream f(dir.path() / "lines.ray", std::ios::binary);
    const std::string chunk(1 << 20, '\n');
    for (int i = 0; i < 128; ++i) f << chunk;
    f << kSphere;
  }
  o = runLimited(dir, "info lines.ray", 600, 20);
  EXPECT_EQ(o.status, 0) << o.err;
}

// A file of one token of `bytes` bytes after `prefix`.
void writeHugeToken(const ScratchDir& dir, const std::string& name, const std::string& prefix, std::size_t bytes) {
  std::ofstream f(dir.path() / name, std::ios::binary);
  f << prefix;
  const std::string chunk(1 << 20, 'x');
  for (std::size_t i = 0; i < bytes / chunk.size(); ++i) f << chunk;
  f << "\n";
}

TEST(HostileInput, ErrorsQuoteALinesWorthOfAHugeToken) {
  ScratchDir dir;
  writeHugeToken(dir, "camera.ray", "#camera 0 0 5 0 0 -1 0 1 0 ", 64 << 20);
  Outcome o = runLimited(dir, "info camera.ray", 700, 20);
  EXPECT_EQ(o.status, 1) << o.err.substr(0, 500);
  EXPECT_NE(o.err.find("camera.ray:1:28: error: #camera: malformed number 'xxxx"), std::string::npos)
      << o.err.substr(0, 500);
  EXPECT_NE(o.err.find("... (67108864 bytes)"), std::string::npos) << o.err.substr(0, 500);
  EXPECT_LT(o.err.size(), 1000u);

  writeHugeToken(dir, "token.nff", "s 0 0 0 1\n", 64 << 20);
  o = runLimited(dir, "info token.nff", 400, 20);
  EXPECT_EQ(o.status, 1) << o.err.substr(0, 500);
  EXPECT_NE(o.err.find("token.nff:2:1: error: a word of more than 4096 bytes"), std::string::npos)
      << o.err.substr(0, 500);
  EXPECT_LT(o.err.size(), 1000u);

  // One NFF line of 64 MB of commands that store nothing (backgrounds): the quote keeps the
  // line's start, the buffer does not grow with the line.
  {
    std::ofstream f(dir.path() / "line.nff", std::ios::binary);
    for (int i = 0; i < (64 << 20) / 8; ++i) f << "b 0 0 0 ";
    f << "b 0 0 x\n";
  }
  o = runLimited(dir, "info line.nff", 400, 30);
  EXPECT_EQ(o.status, 1) << o.err.substr(0, 500);
  EXPECT_NE(o.err.find("line.nff:1:67108871: error: expected background colour (a number), found 'x'"),
            std::string::npos)
      << o.err.substr(0, 500);
  EXPECT_NE(o.err.find("\n  b 0 0 0 b 0 0 0"), std::string::npos) << o.err.substr(0, 500);
  EXPECT_LT(o.err.size(), 1000u);
}

TEST(HostileInput, RestrictPathsRefusesFilesOutsideWithoutQuotingThem) {
  ScratchDir dir;
  std::filesystem::create_directories(dir.path() / "scene");
  dir.write("secret.ray", "top secret line\n");
  dir.write("scene/abs.ray", "#ray_file /etc/passwd\n");
  dir.write("scene/up.ray", "#ray_file ../secret.ray\n");
  std::filesystem::create_symlink(dir.path() / "secret.ray", dir.path() / "scene" / "link.ray");
  dir.write("scene/vialink.ray", "#ray_file link.ray\n");
  for (const char* scene : {"scene/abs.ray", "scene/up.ray", "scene/vialink.ray"}) {
    const Outcome o = runLimited(dir, std::string("info --restrict-paths scene ") + scene, 1024, 10);
    EXPECT_EQ(o.status, 1) << o.err;
    EXPECT_NE(o.err.find("outside the folders --restrict-paths allows"), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find("root:"), std::string::npos) << o.err;
    EXPECT_EQ(o.err.find("top secret"), std::string::npos) << o.err;
  }
  // Without the option the file is read (and quoted, as any other scene error is).
  EXPECT_NE(runLimited(dir, "info scene/up.ray").err.find("top secret"), std::string::npos);

  // Inside: read, through a link or not; the scene itself must be inside too.
  dir.write("scene/ok.ray", "#ray_file part.ray\n#ray_file_instance 0\n");
  dir.write("scene/part.ray", kSphere);
  EXPECT_EQ(runLimited(dir, "info --restrict-paths scene scene/ok.ray").status, 0);
  const Outcome missing =
      runLimited(dir, "info --restrict-paths " + dir.path().string() + "/scene,/nonexistent_folder_x scene/ok.ray");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.err.find("'/nonexistent_folder_x' is not a folder"), std::string::npos) << missing.err;
  const Outcome outside = runLimited(dir, "info --restrict-paths scene secret.ray");
  EXPECT_EQ(outside.status, 1);
  EXPECT_NE(outside.err.find("outside the folders"), std::string::npos) << outside.err;

  // Textures, material libraries and their maps too.
  dir.write("t.ppm", tinyPpm());
  dir.write("scene/tex.ray", "#texture ../t.ppm\n" + kSphere);
  EXPECT_NE(runLimited(dir, "info --restrict-paths scene scene/tex.ray").err.find("outside the folders"),
            std::string::npos);
  dir.write("out.mtl", "newmtl m\nKd 1 0 0\n");
  dir.write("scene/m.obj", "mtllib ../out.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  const Outcome mtl = runLimited(dir, "info --restrict-paths scene scene/m.obj");
  EXPECT_EQ(mtl.status, 1);
  EXPECT_NE(mtl.err.find("outside the folders"), std::string::npos) << mtl.err;
  // render, view and bench take the option too.
  EXPECT_EQ(runLimited(dir, "render --restrict-paths scene scene/ok.ray --res 8 --spp 1 -q -o o.png").status, 0);
  EXPECT_NE(runLimited(dir, "bench --restrict-paths scene scene/up.ray").err.find("outside the folders"),
            std::string::npos);
}

TEST(HostileInput, InstancesOfInstancesAreRefusedEarly) {
  ScratchDir dir;
  dir.write("l0.ray", kSphere);
  for (int level = 1; level <= 9; ++level) {
    std::string text = fmt::format("#ray_file l{}.ray\n", level - 1);
    for (int k = 0; k < 10; ++k) text += "#ray_file_instance 0\n";
    dir.write(fmt::format("l{}.ray", level), text);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome o = runLimited(dir, "info l9.ray", 4096, 60);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_NE(o.err.find("l7.ray:10:1: error: #ray_file_instance: instances would copy 1000000 more primitives"),
            std::string::npos)
      << o.err;
  EXPECT_LT(seconds, 30);
}

// Renders the default scene slowly in a child and sends it `sig` mid-render.
void expectPartialImageOn(int sig, int expectedStatus) {
  ScratchDir dir;
  const std::string out = (dir.path() / "partial.png").string();
  const std::string scene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(kBinary.c_str(), kBinary.c_str(), "render", scene.c_str(), "--res", "400x300", "--spp", "4096", "-q", "-o",
          out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, sig);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), expectedStatus);
  ASSERT_TRUE(std::filesystem::exists(out));
  EXPECT_EQ(loadImage(out).width, 400);
}

TEST(HostileInput, SigtermWritesThePartialImageAndExits143) { expectPartialImageOn(SIGTERM, 143); }
TEST(HostileInput, SighupWritesThePartialImageAndExits129) { expectPartialImageOn(SIGHUP, 129); }

}  // namespace
}  // namespace raygrid::testing
