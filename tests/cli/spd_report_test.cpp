// tools/spd-bench.sh's last step end to end: real `raygrid bench --json` files in, and
// bench/spd_report.py must put their rows into the document's own sections (leaving the rest of
// it alone) and print the geometric means of the ratios those files hold, builds included.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

const std::string kBinary = RAYGRID_BINARY;
const std::string kSource = RAYGRID_SOURCE_DIR;

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The 1-thread ratio of each ray kind in a bench JSON file (primary8, shadow8, primary16 and
// shadow16: the packets), and the build's "build" and "memory" ratios.
std::map<std::string, double> oneThreadRatios(const std::string& json) {
  std::map<std::string, double> ratios;
  const std::regex row("\"kind\": \"(\\w+)\", \"rays\": \\d+, \"threads\": (\\d+),[^}]*\"ratio\": ([0-9.]+)");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), row); it != std::sregex_iterator(); ++it)
    if ((*it)[2] == "1") ratios[(*it)[1]] = std::stod((*it)[3]);
  std::smatch m;
  if (std::regex_search(json, m,
                        std::regex("\"build\": \\{[^}]*\"ratio\": ([0-9.]+)[^}]*\"memory_ratio\": ([0-9.]+)"))) {
    ratios["build"] = std::stod(m[1]);
    ratios["memory"] = std::stod(m[2]);
  }
  return ratios;
}

// The report's own formula (exp of the mean log), so that rounding to two places agrees.
double geomean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += std::log(x);
  return std::exp(sum / double(v.size()));
}

std::string line(const std::string& prefix, double p, double s, double x) {
  return fmt::format("{}geomean time ratio raygrid/embree (1 thread): primary {:.2f}, shadow {:.2f}, secondary {:.2f}",
                     prefix, p, s, x);
}

TEST(SpdReport, PutsTheBenchRowsInItsSectionAndPrintsTheirGeometricMeans) {
  if (shell("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 is not installed";
  const fs::path dir = fs::temp_directory_path() / ("raygrid_spd_report_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "results");
  // Two files named as SPD scenes: teapot_size6 is a default size, tetra_size7 is not. The
  // default scene at two resolutions gives them different ratios.
  const std::string scene = kSource + "/scenes/default.ray";
  const std::map<std::string, std::string> runs = {{"teapot_size6", "16x12"}, {"tetra_size7", "24"}};
  for (const auto& [name, res] : runs)
    ASSERT_EQ(shell(kBinary + " bench " + scene + " --res " + res + " --threads 1 --repeat 1 --json " +
                    (dir / "results" / (name + ".json")).string() + " > /dev/null 2>&1"),
              0)
        << name;
  const std::string teapot = slurp(dir / "results" / "teapot_size6.json");
  const std::string tetra = slurp(dir / "results" / "tetra_size7.json");
  if (teapot.find("\"peer\": null") != std::string::npos) GTEST_SKIP() << "raygrid was built without Embree";
  const auto a = oneThreadRatios(teapot), b = oneThreadRatios(tetra);
  ASSERT_EQ(a.size(), 9u) << teapot;
  ASSERT_EQ(b.size(), 9u) << tetra;

  const fs::path md = dir / "performance.md";
  {
    std::ofstream out(md);
    out << "# raygrid performance\n\nkept before\n\n<!-- spd-bench:begin -->\nan older table\n"
           "<!-- spd-bench:end -->\n\nkept after\n";
  }
  const bool plot = shell("command -v gnuplot > /dev/null 2>&1") == 0;
  const fs::path png = dir / "spd.png";
  const fs::path printed = dir / "stdout.txt";
  ASSERT_EQ(shell(fmt::format("cd {} && python3 {}/bench/spd_report.py bench results {} {} 24 1 > {} 2>&1",
                              dir.string(), kSource, md.string(), plot ? png.string() : "-", printed.string())),
            0)
      << slurp(printed);

  const std::string doc = slurp(md);
  EXPECT_EQ(doc.find("an older table"), std::string::npos) << doc;
  EXPECT_EQ(doc.find("<!-- spd-bench:begin -->"), doc.rfind("<!-- spd-bench:begin -->")) << "two sections:\n" << doc;
  EXPECT_LT(doc.find("kept before"), doc.find("<!-- spd-bench:begin -->")) << doc;
  EXPECT_GT(doc.find("kept after"), doc.find("<!-- spd-bench:end -->")) << doc;
  EXPECT_LT(doc.find("| **teapot_size6** |"), doc.find("| tetra_size7 |")) << doc;  // by family, then size
  EXPECT_NE(doc.find(fmt::format("({:.2f})", a.at("primary"))), std::string::npos) << doc;

  const std::string out = slurp(printed);
  const std::string all =
      line("", geomean({a.at("primary"), b.at("primary")}), geomean({a.at("shadow"), b.at("shadow")}),
           geomean({a.at("secondary"), b.at("secondary")}));
  const std::string defaults = line("default-size scenes (1): ", a.at("primary"), a.at("shadow"), a.at("secondary"));
  std::string packets;
  for (const std::string lanes : {"8", "16"})
    packets += fmt::format(
        "packets of {} (1 thread): geomean time ratio raygrid/embree, all 2 files: primary {:.2f}, shadow {:.2f}; "
        "default-size scenes (1): primary {:.2f}, shadow {:.2f}\n",
        lanes, geomean({a.at("primary" + lanes), b.at("primary" + lanes)}),
        geomean({a.at("shadow" + lanes), b.at("shadow" + lanes)}), a.at("primary" + lanes), a.at("shadow" + lanes));
  packets += fmt::format(
      "build and memory: geomean ratio raygrid/embree, all 2 files: build {:.2f}, memory {:.2f}; default-size scenes "
      "(1): build {:.2f}, memory {:.2f}",
      geomean({a.at("build"), b.at("build")}), geomean({a.at("memory"), b.at("memory")}), a.at("build"),
      a.at("memory"));
  EXPECT_NE(out.find(packets + "\n" + defaults + "\n" + all + "\n"), std::string::npos) << "expected\n"
                                                                                        << packets << "\n"
                                                                                        << defaults << "\n"
                                                                                        << all << "\nat the end of:\n"
                                                                                        << out;
  EXPECT_NE(doc.find("| **teapot_size6** | "), std::string::npos);
  EXPECT_NE(doc.find(fmt::format("({:.2f}) |", a.at("primary8"))), std::string::npos) << "no packet table:\n" << doc;
  EXPECT_NE(doc.find(fmt::format("({:.2f}) |", a.at("shadow16"))), std::string::npos) << "no 4x4 packets:\n" << doc;
  // The build table goes to a section of its own.
  EXPECT_GT(doc.find("<!-- spd-build:begin -->"), doc.find("<!-- spd-bench:end -->")) << doc;
  EXPECT_NE(doc.find(fmt::format("| {:.2f} |", b.at("build"))), std::string::npos) << "no build table:\n" << doc;
  EXPECT_EQ(out.substr(out.size() - all.size() - 1), all + "\n") << "the script's last line:\n" << out;
  if (plot) {
    const std::string image = slurp(png);
    EXPECT_EQ(image.substr(0, 4), "\x89PNG") << "no plot at " << png;
  }
  fs::remove_all(dir);
}

}  // namespace
