// `raygrid bench` end to end on the default scene at a tiny resolution: it runs, prints the
// machine, scene and every ray kind, writes valid-looking JSON, and works without the peer.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "raygrid/cli/bench_rays.h"

namespace fs = std::filesystem;

namespace {

const std::string kBinary = RAYGRID_BINARY;
const std::string kDefaultScene = std::string(RAYGRID_SOURCE_DIR) + "/scenes/default.ray";

struct CommandResult {
  int status = -1;
  std::string out;
};

CommandResult run(const std::string& args) {
  const fs::path dir = fs::temp_directory_path() / ("raygrid_bench_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path log = dir / "stdout.txt";
  const int status = std::system((kBinary + " " + args + " > " + log.string() + " 2>&1").c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(BenchCommand, ReportsMachineSceneAndEveryRayKind) {
  const fs::path json = fs::temp_directory_path() / ("raygrid_bench_" + std::to_string(getpid()) + ".json");
  const CommandResult r =
      run("bench " + kDefaultScene + " --res 40x30 --threads 1,2 --repeat 1 --json " + json.string());
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* needle : {"machine:", "nproc", "scene:", "image 40x30", "primary", "shadow", "secondary",
                             "build:", "primary8", "shadow8"})
    EXPECT_NE(r.out.find(needle), std::string::npos) << needle << " missing from:\n" << r.out;
  const std::string j = slurp(json);
  for (const char* needle :
       {"\"machine\"", "\"results\"", "\"kind\": \"primary\"", "\"threads\": 2", "\"raygrid_mrays\"",
        "\"kind\": \"primary8\"", "\"kind\": \"shadow8\"", "\"packet_single_mismatch\": 0"})
    EXPECT_NE(j.find(needle), std::string::npos) << needle << " missing from:\n" << j;
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(r.out.find("PACKETS DIFFER"), std::string::npos) << r.out;
  fs::remove(json);
}

TEST(BenchCommand, RunsWithoutThePeer) {
  const CommandResult r = run("bench " + kDefaultScene + " --res 24 --threads 1 --repeat 1 --peer none");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("peer: none"), std::string::npos) << r.out;
}

TEST(BenchCommand, RefusesAJsonFileInAMissingFolderBeforeTracing) {
  const fs::path json = fs::temp_directory_path() / ("raygrid_no_such_dir_" + std::to_string(getpid())) / "b.json";
  const CommandResult r = run("bench " + kDefaultScene + " --res 8 --repeat 1 --json " + json.string());
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("--json " + json.string() + ": the folder"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("primary  "), std::string::npos) << "traced before refusing:\n" << r.out;
  EXPECT_FALSE(fs::exists(json.parent_path()));
}

TEST(BenchCommand, RejectsAnUnknownPeer) {
  const CommandResult r = run("bench " + kDefaultScene + " --res 8 --peer pbrt");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("expected embree or none"), std::string::npos) << r.out;
}

TEST(BenchRays, DisagreementCountsHitsAgainstMissesAndRelativeT) {
  const double inf = raygrid::kInfinity;
  EXPECT_EQ(raygrid::countDisagreements({1.0, inf, 2.0, 3.0}, {1.0, inf, 2.0 * (1 + 5e-5), 3.0 * (1 + 2e-4)}), 1u);
  EXPECT_EQ(raygrid::countDisagreements({1.0, inf}, {inf, 1.0}), 2u);
}

}  // namespace
