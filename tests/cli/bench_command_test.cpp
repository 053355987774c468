// `raygrid bench` end to end on the default scene at a tiny resolution: it runs, prints the
// machine, scene and every ray kind, writes valid-looking JSON, and works without the peer.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
  for (const char* needle : {"machine:", "cores", "load average", "threads: 1,2", "repeats: best of 1",
                             "scene:", "image 40x30", "rays: primary 1200, shadow", "primary", "shadow", "secondary",
                             "build:", "primary8", "shadow8", "primary16", "shadow16", "World::intersect16/occluded16"})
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

// Every count in s of `"key": N`.
std::vector<long> numbersOf(const std::string& s, const std::string& key) {
  std::vector<long> out;
  const std::string needle = "\"" + key + "\": ";
  for (auto at = s.find(needle); at != std::string::npos; at = s.find(needle, at + 1))
    out.push_back(std::stol(s.substr(at + needle.size())));
  return out;
}

TEST(BenchCommand, TimesBothPeersTheSameNumberOfRunsUnderEmbreesFasterIsa) {
  const fs::path json = fs::temp_directory_path() / ("raygrid_bench_runs_" + std::to_string(getpid()) + ".json");
  const CommandResult r = run("bench " + kDefaultScene + " --res 32x24 --threads 1 --repeat 2 --json " + json.string());
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string j = slurp(json);
  fs::remove(json);
  if (j.find("\"peer\": null") != std::string::npos) GTEST_SKIP() << "built without Embree";
  for (const char* needle : {"embree ISAs: default (", "build ratio:", "memory ratio:", "rtcIntersect16"})
    EXPECT_NE(r.out.find(needle), std::string::npos) << needle << " missing from:\n" << r.out;
  const auto ours = numbersOf(j, "raygrid_runs"), theirs = numbersOf(j, "embree_runs");
  ASSERT_EQ(ours.size(), 7u) << j;  // primary, 8, 16, shadow, 8, 16, secondary
  ASSERT_EQ(theirs.size(), ours.size()) << j;
  std::size_t timedByEmbree = 0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    EXPECT_EQ(ours[i], 2) << "line " << i << ":\n" << j;
    if (theirs[i]) {
      EXPECT_EQ(theirs[i], ours[i]) << "line " << i << ":\n" << j;
    }
    timedByEmbree += theirs[i] != 0;
  }
  EXPECT_GE(timedByEmbree, 5u) << j;                           // the 16-wide lines need Embree's AVX-512 kernels
  EXPECT_EQ(numbersOf(j, "runs"), std::vector<long>{2}) << j;  // the builds
  EXPECT_GT(numbersOf(j, "embree_peak_bytes").at(0), 0) << j;
  EXPECT_NE(j.find("\"block\": \"4x4\""), std::string::npos) << j;
  // With two ISAs, the line names the one it was timed under and the trial that chose it.
  if (j.find("\"avx2 (") != std::string::npos) {
    EXPECT_NE(j.find("\"embree_trials\": \"default "), std::string::npos) << j;
    EXPECT_NE(j.find("avx2 "), std::string::npos) << j;
  }
}

TEST(BenchCommand, RunsWithoutThePeer) {
  const CommandResult r = run("bench " + kDefaultScene + " --res 24 --threads 1 --repeat 1 --peer none");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("peer: none"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("primary16"), std::string::npos) << r.out;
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
