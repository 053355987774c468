// The raygrid executable loads neither the viewer's SDL2, nor MPI, nor Embree for render, info,
// --version and --help, and hands view, bench and launches of several ranks to raygrid-full.
#include <gtest/gtest.h>

#include <string>

#include "cli_test_support.h"

namespace raygrid::clitest {
namespace {

// The dynamic loader names every library it maps on stderr under LD_DEBUG=files.
RunResult runLoggingLibraries(const Scratch& dir, const std::string& args, const std::string& env = "") {
  return runRaygrid(dir, args, "env LD_DEBUG=files " + env);
}

bool loaded(const RunResult& r, const std::string& library) {
  return r.err.find("file=" + library) != std::string::npos;
}

void expectLean(const RunResult& r) {
  ASSERT_TRUE(loaded(r, "libc.so")) << "the loader named no library:\n" << r.err;
  for (const char* library : {"libSDL2", "libmpi", "libembree"}) EXPECT_FALSE(loaded(r, library)) << library;
}

TEST(LeanStart, VersionHelpRenderAndInfoLoadNoViewerMpiOrEmbree) {
  Scratch dir("lean");
  RunResult r = runLoggingLibraries(dir, "--version");
  EXPECT_EQ(r.status, 0);
  expectLean(r);
  r = runLoggingLibraries(dir, "--help");
  EXPECT_EQ(r.status, 0);
  expectLean(r);
  r = runLoggingLibraries(dir, "render '" + kDefaultScene + "' --res 16x16 --spp 1 -q -o out.png");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out.png"));
  expectLean(r);
  r = runLoggingLibraries(dir, "info '" + kDefaultScene + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  expectLean(r);
}

#ifdef RAYGRID_HAVE_VIEWER
constexpr bool kHaveViewer = true;
#else
constexpr bool kHaveViewer = false;
#endif
#ifdef RAYGRID_HAVE_MPI
constexpr bool kHaveMpi = true;
#else
constexpr bool kHaveMpi = false;
#endif
#ifdef RAYGRID_HAVE_EMBREE
constexpr bool kHaveEmbree = true;
#else
constexpr bool kHaveEmbree = false;
#endif

// raygrid ARGS ran in the full program: it exits 0, prints `shows` and has mapped `library`
// when the build has that part.
void expectFullProgram(const std::string& args, const std::string& env, const std::string& shows, bool built,
                       const std::string& library) {
  Scratch dir("full");
  const RunResult r = runLoggingLibraries(dir, args, env);
  EXPECT_EQ(r.status, 0) << args << ": " << r.err;
  EXPECT_NE(r.out.find(shows), std::string::npos) << args << ": " << r.out;
  if (built) {
    EXPECT_TRUE(loaded(r, library)) << args << ": no " << library;
  }
}

TEST(LeanStart, ViewBenchAndSeveralRanksRunInTheFullProgram) {
  // The lean executable registers view and bench by name only: their options come from the full one.
  expectFullProgram("bench --help", "", "--peer", kHaveEmbree, "libembree");
  expectFullProgram("view --help", "", "--refresh-ms", kHaveViewer, "libSDL2");
  expectFullProgram("--version", "OMPI_COMM_WORLD_SIZE=2 OMPI_COMM_WORLD_RANK=0", "raygrid ", kHaveMpi, "libmpi");
}

// The commands the lean executable runs itself say what the full one would, to the byte.
TEST(LeanStart, HelpTextsAreTheFullProgramsOwn) {
  Scratch dir("help");
  const std::string full = (fs::path(kBinary).parent_path() / "raygrid-full").string();
  for (const std::string args : {"--help", "render --help", "info --help", "--version"}) {
    const RunResult lean = runRaygrid(dir, args);
    const int status = std::system(("'" + full + "' " + args + " >'" + (dir / "full").string() + "'").c_str());
    EXPECT_EQ(lean.status, WIFEXITED(status) ? WEXITSTATUS(status) : -1) << args;
    EXPECT_EQ(lean.out, readText(dir / "full")) << args;
    EXPECT_FALSE(lean.out.empty()) << args;
  }
}

TEST(LeanStart, AMissingFullProgramIsNamed) {
  Scratch dir("alone");
  fs::copy_file(kBinary, dir / "raygrid");
  // The copy alone: render's commands run, view's are refused naming the file it looked for.
  const auto runCopy = [&](const std::string& args) {
    const int status = std::system(("cd '" + dir.path().string() + "' && ./raygrid " + args + " >out 2>err").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(runCopy("--version"), 0) << readText(dir / "err");
  EXPECT_EQ(runCopy("view '" + kDefaultScene + "'"), 1);
  const std::string err = readText(dir / "err");
  EXPECT_NE(
      err.find("cannot run " + (fs::canonical(dir.path()) / "raygrid-full").string() + ": No such file or directory"),
      std::string::npos)
      << err;
}

}  // namespace
}  // namespace raygrid::clitest
