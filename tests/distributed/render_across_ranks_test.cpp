// 'raygrid render' under mpirun on one machine: the image of 1, 2, 3 and 4 ranks is the image
// of one process byte for byte; --stats lists every rank; a killed rank ends the job naming it
// and writes nothing; SIGINT to rank 0 keeps the partial image; a scene error is printed once.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "../cli/command_runner.h"
#include "raygrid/io/image_io.h"

namespace fs = std::filesystem;
using namespace raygrid;
using namespace raygrid::command_test;

namespace {

// CI runs as root, which Open MPI refuses unless told twice.
std::string mpirun(int ranks) {
#ifdef RAYGRID_HAVE_MPI
  return "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " + std::string(RAYGRID_MPIEXEC) +
         " --oversubscribe -n " + std::to_string(ranks) + " ";
#else
  return "env OMPI_COMM_WORLD_SIZE=" + std::to_string(ranks) + " OMPI_COMM_WORLD_RANK=0 ";
#endif
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// Starts mpirun in the background (its own process group); returns its pid.
pid_t spawn(const std::string& cmd) {
  const std::string shell = "exec " + cmd + " 2>" + stderrPath();  // the parent's pid names the file
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    execl("/bin/sh", "sh", "-c", shell.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// The pid of the process of the given rank below mpirun (it sets OMPI_COMM_WORLD_RANK), or 0.
pid_t rankPid(pid_t launcher, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::istringstream stat(readBytes(e.path() / "stat"));
    std::string pid, comm, state;
    long parent = 0;
    stat >> pid >> comm >> state >> parent;
    if (parent != launcher) continue;
    std::string env = readBytes(e.path() / "environ");
    std::replace(env.begin(), env.end(), '\0', '\n');
    if (count("\n" + env + "\n", "\n" + want + "\n") > 0) return pid_t(std::stol(pid));
  }
  return 0;
}

// Waits for a rank to appear and to have rendered for a while.
pid_t waitForRank(pid_t launcher, int rank) {
  for (int i = 0; i < 200; ++i) {
    if (const pid_t p = rankPid(launcher, rank)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      return p;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Starts a render of many samples on `ranks` ranks, sends `signal` to one of them once it has
// rendered for a while, and returns mpirun's exit status (-2 if the rank never showed up).
int signalRankMidFrame(int ranks, int rank, int signal, const fs::path& out) {
  const pid_t launcher = spawn(mpirun(ranks) + kBinary + " render " + kDefaultScene +
                               " --res 300x200 --spp 4096 --threads 1 -q -o " + out.string());
  const pid_t target = waitForRank(launcher, rank);
  if (target > 0) kill(target, signal);
  const int status = waitExit(launcher);
  return target > 0 ? status : -2;
}

}  // namespace

#ifdef RAYGRID_HAVE_MPI
#define REQUIRE_MPI()
#else
#define REQUIRE_MPI() GTEST_SKIP() << "built without MPI"
#endif

TEST(RenderAcrossRanks, EveryRankCountGivesTheBytesOfOneProcess) {
  REQUIRE_MPI();
  const fs::path dir = tempDir();
  // Edge tiles, five passes, soft shadows and glossy rays: every kind of sum.
  const std::string options =
      " render " + kDefaultScene + " --res 72x40 --spp 16 --seed 11 --light-radius 0.3 --gloss 0.1 -q -o ";
  ASSERT_EQ(run(kBinary + options + (dir / "one.pfm").string() + " --threads 2"), 0) << lastStderr();
  const std::string expected = readBytes(dir / "one.pfm");
  ASSERT_GT(expected.size(), 72u * 40u * 12u);
  for (int ranks = 1; ranks <= 4; ++ranks) {
    const fs::path out = dir / ("ranks" + std::to_string(ranks) + ".pfm");
    ASSERT_EQ(run(mpirun(ranks) + kBinary + options + out.string() + " --threads 1"), 0)
        << ranks << ": " << lastStderr();
    EXPECT_EQ(readBytes(out), expected) << ranks << " ranks";
  }
}

TEST(RenderAcrossRanks, StatsListEveryRankAndSumToTheWholeFrame) {
  REQUIRE_MPI();
  const fs::path dir = tempDir();
  const std::string options = " render " + kDefaultScene + " --res 64x48 --spp 4 --threads 1 -q --stats -o ";
  ASSERT_EQ(run(kBinary + options + (dir / "one.png").string()), 0);
  const std::string single = lastStderr();
  ASSERT_EQ(run(mpirun(3) + kBinary + options + (dir / "three.png").string()), 0) << lastStderr();
  const std::string err = lastStderr();
  EXPECT_EQ(readBytes(dir / "three.png"), readBytes(dir / "one.png"));
  // The summed ray counts are those of one process.
  const std::regex raysLine("stats: rays [^\n]*");
  std::smatch a, b;
  ASSERT_TRUE(std::regex_search(single, a, raysLine)) << single;
  ASSERT_TRUE(std::regex_search(err, b, raysLine)) << err;
  EXPECT_EQ(a.str(), b.str());
  // One line per rank; their tiles add up to 4 x 3 tiles times 3 passes, their rays to the total.
  const std::regex rankLine(R"(stats: rank (\d) \([^)]*\): 1 threads, (\d+) tiles, (\d+) rays, busy)");
  int ranks = 0;
  long tiles = 0, rays = 0;
  for (auto it = std::sregex_iterator(err.begin(), err.end(), rankLine); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ(std::stoi((*it)[1]), ranks);
    ++ranks;
    tiles += std::stol((*it)[2]);
    rays += std::stol((*it)[3]);
  }
  EXPECT_EQ(ranks, 3) << err;
  EXPECT_EQ(tiles, 4 * 3 * 3);
  std::smatch total;
  ASSERT_TRUE(std::regex_search(err, total, std::regex(R"(\(total (\d+)\))")));
  EXPECT_EQ(rays, std::stol(total[1]));
}

TEST(RenderAcrossRanks, AKilledRankEndsTheJobNamingItAndWritesNothing) {
  REQUIRE_MPI();
  const fs::path out = tempDir() / "kept.png";
  std::ofstream(out) << "previous contents";
  const int status = signalRankMidFrame(3, 2, SIGKILL, out);
  EXPECT_NE(status, -2);
  EXPECT_NE(status, 0);
  const std::string err = lastStderr();
  EXPECT_NE(err.find("rank 2"), std::string::npos) << err;
  EXPECT_NE(err.find("signal 9"), std::string::npos) << err;
  EXPECT_NE(err.find("no image written"), std::string::npos) << err;
  EXPECT_EQ(readBytes(out), "previous contents");
  int files = 0;
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    files += e.path().filename().string().find("kept.png") != std::string::npos;
  EXPECT_EQ(files, 1);  // no temporary file left behind
}

TEST(RenderAcrossRanks, InterruptingRankZeroWritesThePartialImage) {
  REQUIRE_MPI();
  const fs::path out = tempDir() / "partial.png";
  fs::remove(out);
  EXPECT_EQ(signalRankMidFrame(2, 0, SIGINT, out), 130);
  const std::string err = lastStderr();
  EXPECT_NE(err.find("interrupted: wrote the partial image"), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(out));
  const Image img = loadImage(out.string());
  EXPECT_EQ(img.width, 300);
  double sum = 0;
  for (const auto& p : img.pixels) sum += p.x + p.y + p.z;
  EXPECT_GT(sum, 0);  // the first pass is in
}

TEST(RenderAcrossRanks, ASceneErrorIsPrintedOnceAndEveryRankFails) {
  REQUIRE_MPI();
  const fs::path dir = tempDir();
  const fs::path scene = dir / "bad.ray";
  std::ofstream(scene) << "#camera 0 0 5  0 0 -1  0 1 0  0.5\n#shape_sphere 1 2\n";
  const fs::path out = dir / "bad.png";
  EXPECT_NE(run(mpirun(3) + kBinary + " render " + scene.string() + " -o " + out.string()), 0);
  const std::string err = lastStderr();
  EXPECT_EQ(count(err, "bad.ray:2:"), 1) << err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(RenderAcrossRanks, ABuildWithoutMpiRefusesSeveralRanks) {
#ifdef RAYGRID_HAVE_MPI
  GTEST_SKIP() << "built with MPI";
#endif
  const fs::path out = tempDir() / "none.png";
  EXPECT_EQ(run(mpirun(2) + kBinary + " render " + kDefaultScene + " --res 16 --spp 1 -o " + out.string()), 1);
  EXPECT_NE(lastStderr().find("built without MPI"), std::string::npos) << lastStderr();
  EXPECT_FALSE(fs::exists(out));
}
