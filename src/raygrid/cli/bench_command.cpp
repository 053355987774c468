// The 'bench' subcommand: raygrid's World against Embree 3 on identical primary, shadow and
// secondary ray sets, one thread and all threads, interleaved, with the rays they disagree on.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "raygrid/cli/bench_rays.h"
#include "raygrid/cli/bench_trace.h"
#include "raygrid/cli/commands.h"
#include "raygrid/cli/scene_setup.h"
#include "raygrid/geometry/triangle_quad.h"
#include "raygrid/io/atomic_file.h"
#include "raygrid/math/cpu_features.h"
#include "raygrid/render/camera.h"

namespace raygrid {

class EmbreeScene;  // defined only with RAYGRID_HAVE_EMBREE

namespace {

// Above this share of disagreeing rays the two peers are not solving the same problem.
constexpr double kMaxDisagreement = 0.0005;
// Disagreeing rays per line judged against the brute force (about a millisecond each on 10^6
// primitives): enough to say which peer is wrong without a broken build taking hours.
constexpr std::size_t kMaxJudged = 2000;

struct BenchOptions {
  SceneOptions scene;
  std::string resolution = "1024x1024";
  std::vector<int> threads{1, 0};
  std::string peer = "embree";
  std::string json;
  int repeat = 3;
  std::uint64_t seed = 1;
  int dump = 0;  // disagreeing rays to print per set
};

// What the bench asks of an Embree device, here so that the code around them also builds
// without Embree (where no device is ever made).
#ifdef RAYGRID_HAVE_EMBREE
const std::string& isaOf(const EmbreeScene* e) { return e->isa(); }
bool runsNatively(const EmbreeScene* e, int lanes) {
  const EmbreeKernels k = e->kernels();
  return lanes == 16 ? k.native16 : lanes == 8 ? k.native8 : true;
}
std::size_t peakBytesOf(const EmbreeScene* e) { return e->peakMemoryBytes(); }
bool processorHasAvx2() { return cpuHasAvx2(); }
#else
std::string isaOf(const EmbreeScene*) { return ""; }
bool runsNatively(const EmbreeScene*, int) { return false; }
std::size_t peakBytesOf(const EmbreeScene*) { return 0; }
#endif

// A run of one peer over one line's rays; results are each ray's answer.
using BenchRun = std::function<TraceTiming(BenchResults&)>;

// One configuration Embree can be timed under: a device (its ISA) and, for packets, the context
// flag.
struct EmbreeConfig {
  const EmbreeScene* scene = nullptr;
  bool packets = false, coherent = false;
  std::string label() const {
    return packets ? fmt::format("{} {}", isaOf(scene), coherent ? "coherent" : "incoherent") : isaOf(scene);
  }
};

// What timeBoth measured: each peer's best time of the same number of runs.
struct TimedPair {
  double raygridSeconds = 0, embreeSeconds = 0;  // embreeSeconds 0: no peer
  bool cpuTime = false;
  int runs = 0;                // of each peer that count
  std::size_t chosen = 0;      // the configuration Embree was timed under
  std::vector<double> trials;  // each configuration's trial, when there were several
  BenchResults ours, theirs;
};

// Embree's configuration is chosen first by one trial run of each (when there are several),
// then raygrid and the chosen configuration are timed `repeat` times each, interleaved (the
// machine's speed drifts, so each repetition runs both back to back), and the best of each
// counts: each peer's number is the best of the same count of runs.
TimedPair timeBoth(int repeat, const BenchRun& raygrid, const std::vector<BenchRun>& embree) {
  TimedPair out;
  BenchResults scratch;
  if (embree.size() > 1) {
    for (const BenchRun& run : embree) out.trials.push_back(run(scratch).seconds);
    out.chosen = std::size_t(std::min_element(out.trials.begin(), out.trials.end()) - out.trials.begin());
  }
  out.runs = repeat;
  for (int k = 0; k < repeat; ++k) {
    const TraceTiming a = raygrid(out.ours);
    out.cpuTime = a.cpuTime;
    out.raygridSeconds = k == 0 ? a.seconds : std::min(out.raygridSeconds, a.seconds);
    if (!embree.empty()) {
      const TraceTiming b = embree[out.chosen](out.theirs);
      out.embreeSeconds = k == 0 ? b.seconds : std::min(out.embreeSeconds, b.seconds);
    }
  }
  return out;
}

// One measured line: a ray kind at a thread count, single rays or packets of image blocks.
struct BenchRow {
  BenchRayKind kind = BenchRayKind::Primary;
  int lanes = 0;                   // 0: single rays; 8: 4×2 blocks; 16: 4×4 blocks
  std::string embreeConfig;        // the configuration Embree was timed under ("" without it)
  std::string embreeTrials;        // "config seconds, ..." when there were several
  std::string embreeNote;          // why Embree has no time on this line
  std::size_t packetMismatch = 0;  // packets: rays whose raygrid answer differs from its single-ray one
  std::size_t rays = 0;
  int threads = 1, runs = 0;
  bool cpuTime = false;
  double raygridSeconds = 0, embreeSeconds = 0;  // embreeSeconds 0: no peer
  std::size_t disagree = 0;
  BenchArbitration judged;                  // which peer the brute force says is wrong, on disagreeing rays
  double cellsPerRay = 0, testsPerRay = 0;  // raygrid's grid, from an untimed pass
};

// The builds: raygrid's grid against Embree's rtcCommitScene, both on every core, and the
// memory each holds.
struct BuildRow {
  double raygridSeconds = 0, embreeSeconds = 0;
  int runs = 0;
  std::string embreeConfig, embreeTrials, memoryConfig;
  std::size_t raygridBytes = 0, embreePeakBytes = 0;
};

std::string primName(const std::optional<Hit>& h) {
  if (!h) return "none";
  const char* kind = h->prim.kind == PrimKind::Triangle ? "triangle"
                     : h->prim.kind == PrimKind::Sphere ? "sphere"
                                                        : "plane";
  return fmt::format("{} {}", kind, h->prim.index);
}

double mrays(std::size_t rays, double seconds) { return seconds > 0 ? double(rays) / seconds * 1e-6 : 0.0; }
double mib(std::size_t bytes) { return double(bytes) / (1024.0 * 1024.0); }
double ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string trialsText(const std::vector<EmbreeConfig>& configs, const std::vector<double>& trials) {
  std::string out;
  for (std::size_t i = 0; i < trials.size(); ++i)
    out += fmt::format("{}{} {:.4g} s", i ? ", " : "", configs[i].label(), trials[i]);
  return out;
}

struct BenchReport {
  std::string machine, scene, when, layout, lightNote, gridRes, simd, load, threads, isaNote;
  int width = 0, height = 0, nproc = 1, repeat = 1;
  std::size_t triangles = 0, spheres = 0, cones = 0, planes = 0;
  std::size_t primaryRays = 0, shadowRays = 0, secondaryRays = 0;
  double worldSeconds = 0, gridSeconds = 0;
  std::size_t raygridBytes = 0, gridBytes = 0;
  std::vector<std::string> embreeIsas;
  bool havePeer = false;
  BuildRow build;
  std::vector<BenchRow> rows;
};

// After a line: Embree's configuration, and any ray on which raygrid's packet answer is not its
// single-ray one (there must be none: that is a bug, and the exit status says so).
std::string rowNote(const BenchRow& row) {
  std::string note = row.embreeSeconds > 0    ? "  " + row.embreeConfig
                     : row.embreeNote.empty() ? ""
                                              : "  " + row.embreeNote;
  if (row.packetMismatch) note += fmt::format("  PACKETS DIFFER FROM SINGLE RAYS ON {} RAYS", row.packetMismatch);
  return note;
}

std::string rowName(const BenchRow& row) {
  return std::string(benchRayKindName(row.kind)) + (row.lanes ? std::to_string(row.lanes) : "");
}

void printReport(const BenchReport& r) {
  fmt::print("machine: {}, {} cores (hardware threads), load average {} (1, 5, 15 min, at the start)\n", r.machine,
             r.nproc, r.load);
  fmt::print("threads: {}; repeats: best of {} runs{}\n", r.threads, r.repeat,
             r.havePeer ? " for each peer (Embree: of the configuration its trial chose)" : "");
  fmt::print("scene: {} ({} triangles, {} spheres, {} cones, {} planes), image {}x{}\n", r.scene, r.triangles,
             r.spheres, r.cones, r.planes, r.width, r.height);
  fmt::print("rays: primary {}, shadow {}, secondary {}\n", r.primaryRays, r.shadowRays, r.secondaryRays);
  fmt::print("{}\n", r.lightNote);
  fmt::print(
      "build: raygrid world {:.3f} s (TBB, up to {} threads; grid {} in {:.3f} s), {:.1f} MiB (grid {:.1f} MiB)\n",
      r.worldSeconds, r.nproc, r.gridRes, r.gridSeconds, mib(r.raygridBytes), mib(r.gridBytes));
  fmt::print("raygrid triangle tests: {}\n", r.simd);
  if (r.havePeer) {
    std::string isas;
    for (const std::string& isa : r.embreeIsas) isas += (isas.empty() ? "" : ", ") + isa;
    fmt::print("embree ISAs: {}; each line is timed under the faster by a trial run of each, named after the line{}\n",
               isas, r.isaNote.empty() ? "" : "; " + r.isaNote);
    fmt::print("{}\n", r.layout);
    const BuildRow& b = r.build;
    fmt::print(
        "build ratio: raygrid grid {:.4f} s, embree rtcCommitScene {:.4f} s ({}), both on every core ({}), best of {}: "
        "ratio {:.2f}\n",
        b.raygridSeconds, b.embreeSeconds, b.embreeConfig, r.nproc, b.runs, ratio(b.raygridSeconds, b.embreeSeconds));
    fmt::print(
        "memory ratio: raygrid {:.2f} MiB (World::geometryBytes, grid memoryBytes, shadowGridsBytes), "
        "embree {:.2f} MiB (memory monitor's peak, {}): ratio {:.2f}\n",
        mib(b.raygridBytes), mib(b.embreePeakBytes), b.memoryConfig,
        ratio(double(b.raygridBytes), double(b.embreePeakBytes)));
    fmt::print(
        "rays: primary from the renderer's Camera (pixel centres) in double for raygrid, rounded once to float by "
        "Embree; shadow and secondary from raygrid's primary hits, exact in float for both; geometry float for both\n");
  } else {
    fmt::print("peer: none (raygrid alone{})\n",
#ifdef RAYGRID_HAVE_EMBREE
               ", --peer none"
#else
               "; built without Embree"
#endif
    );
  }
  fmt::print("timing: 1 thread = thread CPU time, more = wall time; peers interleaved\n");
  fmt::print(
      "packets: primary8/shadow8 = 4x2 pixel blocks, raygrid World::intersect8/occluded8{}; primary16/shadow16 = 4x4 "
      "blocks, raygrid World::intersect16/occluded16{}\n",
      r.havePeer ? " against rtcIntersect8/rtcOccluded8" : "",
      r.havePeer ? " against rtcIntersect16/rtcOccluded16 (devices with native 16-wide kernels only)" : "");
  fmt::print(
      "disagree: hit against miss, or t beyond 1e-4 relative; 'wrong rg/em': of the disagreeing rays (up to {}), "
      "those on which raygrid / Embree differ from the double brute force by the same rule\n",
      kMaxJudged);
  fmt::print("{:<10} {:>9} {:>7} {:>14} {:>14} {:>16} {:>10} {:>9} {:>13} {:>11}  {}\n", "rays", "count", "threads",
             "raygrid Mray/s", "embree Mray/s", "time rg/embree", "disagree", "share", "wrong rg/em", "cells/tests",
             r.havePeer ? "embree config" : "");
  for (const BenchRow& row : r.rows) {
    const double share = row.rays ? double(row.disagree) / double(row.rays) : 0.0;
    if (r.havePeer && row.embreeSeconds > 0)
      fmt::print("{:<10} {:>9} {:>7} {:>14.3f} {:>14.3f} {:>16.3f} {:>10} {:>8.4f}% {:>13} {:>5.1f}/{:<5.1f}{}{}\n",
                 rowName(row), row.rays, row.threads, mrays(row.rays, row.raygridSeconds),
                 mrays(row.rays, row.embreeSeconds), ratio(row.raygridSeconds, row.embreeSeconds), row.disagree,
                 100 * share, fmt::format("{}/{}", row.judged.raygridWrong, row.judged.peerWrong), row.cellsPerRay,
                 row.testsPerRay, rowNote(row),
                 share > kMaxDisagreement ? "  OVER 0.05 %: check before trusting these numbers" : "");
    else
      fmt::print("{:<10} {:>9} {:>7} {:>14.3f} {:>14} {:>16} {:>10} {:>9} {:>13} {:>5.1f}/{:<5.1f}{}\n", rowName(row),
                 row.rays, row.threads, mrays(row.rays, row.raygridSeconds), "-", "-", "-", "-", "-", row.cellsPerRay,
                 row.testsPerRay, rowNote(row));
  }
}

void writeJson(const BenchReport& r, const std::string& path) {
  std::string out;
  auto f = std::back_inserter(out);
  fmt::format_to(f, "{{\n  \"machine\": {}, \"nproc\": {}, \"date\": {}, \"load_average\": {},\n",
                 jsonString(r.machine), r.nproc, jsonString(r.when), jsonString(r.load));
  fmt::format_to(f,
                 "  \"scene\": {}, \"triangles\": {}, \"spheres\": {}, \"cones\": {}, \"planes\": {}, \"width\": {}, "
                 "\"height\": {},\n",
                 jsonString(r.scene), r.triangles, r.spheres, r.cones, r.planes, r.width, r.height);
  fmt::format_to(f, "  \"primary_rays\": {}, \"shadow_rays\": {}, \"secondary_rays\": {},\n", r.primaryRays,
                 r.shadowRays, r.secondaryRays);
  fmt::format_to(f, "  \"grid\": {}, \"raygrid_build_s\": {:.6f}, \"grid_build_s\": {:.6f}, \"raygrid_bytes\": {},\n",
                 jsonString(r.gridRes), r.worldSeconds, r.gridSeconds, r.raygridBytes);
  fmt::format_to(f, "  \"raygrid_simd\": {},\n", jsonString(r.simd));
  std::string isas;
  for (const std::string& isa : r.embreeIsas) isas += (isas.empty() ? "" : ", ") + jsonString(isa);
  const BuildRow& b = r.build;
  fmt::format_to(f, "  \"peer\": {}, \"embree_isas\": [{}], \"repeat\": {},\n", r.havePeer ? "\"embree\"" : "null",
                 isas, r.repeat);
  fmt::format_to(f,
                 "  \"build\": {{\"raygrid_grid_s\": {:.6f}, \"embree_commit_s\": {:.6f}, \"embree_config\": {}, "
                 "\"embree_trials\": {}, \"runs\": {}, \"ratio\": {:.4f}, \"raygrid_bytes\": {}, "
                 "\"embree_peak_bytes\": {}, \"memory_config\": {}, \"memory_ratio\": {:.4f}}},\n",
                 b.raygridSeconds, b.embreeSeconds, jsonString(b.embreeConfig), jsonString(b.embreeTrials), b.runs,
                 ratio(b.raygridSeconds, b.embreeSeconds), b.raygridBytes, b.embreePeakBytes,
                 jsonString(b.memoryConfig), ratio(double(b.raygridBytes), double(b.embreePeakBytes)));
  fmt::format_to(f, "  \"results\": [\n");
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const BenchRow& row = r.rows[i];
    fmt::format_to(
        f,
        "    {{\"kind\": \"{}\", \"rays\": {}, \"threads\": {}, \"raygrid_s\": {:.6f}, \"embree_s\": {:.6f}, "
        "\"raygrid_mrays\": {:.4f}, \"embree_mrays\": {:.4f}, \"ratio\": {:.4f}, \"disagree\": {}, "
        "\"judged\": {}, \"raygrid_wrong\": {}, \"embree_wrong\": {}, \"cells_per_ray\": {:.3f}, "
        "\"tests_per_ray\": {:.3f}, \"raygrid_runs\": {}, \"embree_runs\": {}, \"embree_config\": {}, "
        "\"embree_trials\": {}{}}}{}\n",
        rowName(row), row.rays, row.threads, row.raygridSeconds, row.embreeSeconds, mrays(row.rays, row.raygridSeconds),
        mrays(row.rays, row.embreeSeconds), ratio(row.raygridSeconds, row.embreeSeconds), row.disagree,
        row.judged.judged, row.judged.raygridWrong, row.judged.peerWrong, row.cellsPerRay, row.testsPerRay, row.runs,
        row.embreeSeconds > 0 ? row.runs : 0, row.embreeSeconds > 0 ? jsonString(row.embreeConfig) : "null",
        jsonString(row.embreeTrials),
        row.lanes ? fmt::format(", \"packet\": {}, \"block\": \"{}\", \"packet_single_mismatch\": {}", row.lanes,
                                row.lanes == 16 ? "4x4" : "4x2", row.packetMismatch)
                  : std::string(),
        i + 1 < r.rows.size() ? "," : "");
  }
  fmt::format_to(f, "  ]\n}}\n");
  writeFileAtomically(path, out, "bench: JSON file '" + path + "'");
}

// Fills a row's times, disagreements and Embree configuration from what timeBoth measured.
void finishRow(BenchRow& row, const World& world, const BenchRaySet& set, const std::vector<EmbreeConfig>& configs,
               const TimedPair& timed) {
  row.raygridSeconds = timed.raygridSeconds;
  row.embreeSeconds = timed.embreeSeconds;
  row.cpuTime = timed.cpuTime;
  row.runs = timed.runs;
  if (configs.empty()) return;
  row.embreeConfig = configs[timed.chosen].label();
  row.embreeTrials = trialsText(configs, timed.trials);
  row.disagree = countDisagreements(timed.ours, timed.theirs);
  row.judged = arbitrate(world, set, timed.ours, timed.theirs, kMaxJudged);
}

// The packet line of a set in blocks of `lanes` pixels: raygrid's packets against Embree's, under
// every configuration whose device runs that width natively; `single` is raygrid's single-ray
// answers, which the packets must repeat.
BenchRow packetRow(const World& world, const std::vector<const EmbreeScene*>& embrees, const BenchRaySet& set,
                   int width, int height, int lanes, int threads, int repeat, const BenchResults& single) {
  BenchRow row;
  row.kind = set.kind;
  row.lanes = lanes;
  row.rays = set.size();
  row.threads = threads;
  const BenchPackets packets = makeBenchPackets(set, width, height, 4, lanes / 4);
  const TraversalStats counted = countRaygrid(world, set, &packets);
  row.cellsPerRay = double(counted.cellsVisited) / double(set.size());
  row.testsPerRay = double(counted.primTests) / double(set.size());
  std::vector<EmbreeConfig> configs;
  for (const EmbreeScene* e : embrees) {
    if (!runsNatively(e, lanes)) continue;
    for (bool coherent : {true, false}) configs.push_back(EmbreeConfig{e, true, coherent});
  }
  if (!embrees.empty() && configs.empty())
    row.embreeNote = fmt::format("embree: no device with native {}-wide kernels", lanes);
  std::vector<BenchRun> runs;
#ifdef RAYGRID_HAVE_EMBREE
  for (const EmbreeConfig& c : configs)
    runs.push_back(
        [&, c](BenchResults& out) { return traceEmbreePackets(*c.scene, set, packets, threads, c.coherent, out); });
#endif
  const TimedPair timed = timeBoth(
      repeat, [&](BenchResults& out) { return traceRaygridPackets(world, set, packets, threads, out); }, runs);
  for (std::size_t i = 0; i < timed.ours.size(); ++i)
    row.packetMismatch += std::bit_cast<std::uint64_t>(timed.ours[i]) != std::bit_cast<std::uint64_t>(single[i]);
  finishRow(row, world, set, configs, timed);
  return row;
}

int runBench(const BenchOptions& opt) {
  if (opt.peer != "embree" && opt.peer != "none")
    throw std::invalid_argument(fmt::format("bench: --peer {}: expected embree or none", opt.peer));
  // Refused before minutes of loading and tracing, not after.
  if (!opt.json.empty()) checkCanCreate(opt.json, "bench: --json");
  checkSceneOptions(opt.scene);
  const Resolution res = parseResolution(opt.resolution);
  checkFilmFits(res.width, res.height);  // the rays of one image take more than its film
  BenchReport report;
  report.machine = cpuModel();
  report.nproc = hardwareThreads();
  report.load = loadAverage();
  report.when = isoNow();
  report.width = res.width;
  report.height = res.height;
  report.repeat = std::max(1, opt.repeat);
  for (int t : opt.threads)
    report.threads += fmt::format("{}{}", report.threads.empty() ? "" : ",", t <= 0 ? report.nproc : t);

  LoadedWorld loaded = loadWorld(opt.scene, stderr, [&opt](SceneDesc& desc) {
#ifdef RAYGRID_HAVE_EMBREE
    if (opt.peer == "embree") {  // both peers then hold the same float scene
      roundGeometryToFloat(desc);
      putWidestCornerFirst(desc);
    }
#else
    (void)opt, (void)desc;
#endif
  });
  const SceneDesc& desc = loaded.desc;
  const World& world = loaded.world;
  report.worldSeconds = loaded.buildSeconds;
  report.gridSeconds = world.grid().buildSeconds();
  report.gridRes = world.grid().resolution().str();
  report.raygridBytes = world.geometryBytes() + world.grid().memoryBytes() + world.shadowGridsBytes();
  report.gridBytes = world.grid().memoryBytes();
  const GridStats occupancy = world.grid().occupancy();
  report.simd = occupancy.leafBlocks
                    ? fmt::format(
                          "SSE2 pairs, and AVX fours in {} blocks ({:.1f} MiB) of the leaves of at least {} "
                          "triangles",
                          occupancy.leafBlocks, mib(occupancy.leafBlockBytes), occupancy.minTrianglesPerBlockedLeaf)
                    : std::string(quadTestAvailable() ? "SSE2 pairs (no leaf crowded enough for blocks)"
                                                      : "SSE2 pairs (no AVX, or RAYGRID_SIMD=sse2)");
  report.scene = desc.sourcePath.empty() ? opt.scene.path : desc.sourcePath;
  report.triangles = world.triangles().size();
  report.cones = desc.cones.size();
  report.spheres = world.spheres().size() - report.cones;
  report.planes = world.planes().size();

  std::vector<const EmbreeScene*> embrees;
#ifdef RAYGRID_HAVE_EMBREE
  std::vector<std::unique_ptr<EmbreeScene>> owned;
  if (opt.peer == "embree") {
    owned.push_back(std::make_unique<EmbreeScene>(world));
    report.havePeer = true;
    report.layout = owned.front()->layout().note;
    // Embree's own choice here is AVX-512, slower than AVX2 for single rays on some processors:
    // both are timed. isa=avx2 is asked for only when this Embree's default kernels are AVX-512
    // (native 16-wide), so AVX2 is a different kernel set, and the processor has AVX2.
    const EmbreeKernels defaults = owned.front()->kernels();
    report.embreeIsas.push_back("default (" + defaults.name() + " kernels)");
    if (!defaults.native16) {
      report.isaNote = "isa=avx2 not timed: the default kernels are not AVX-512";
    } else if (!processorHasAvx2()) {
      report.isaNote = "isa=avx2 not timed: the processor has no AVX2";
    } else {
      auto avx2 = std::make_unique<EmbreeScene>(world, "avx2");
      const EmbreeKernels k = avx2->kernels();
      if (k.native8 && !k.native16) {
        report.embreeIsas.push_back("avx2 (" + k.name() + " kernels)");
        owned.push_back(std::move(avx2));
      } else {
        report.isaNote = "isa=avx2 not timed: the device it gives runs " + k.name() + " kernels";
      }
    }
    for (const auto& e : owned) embrees.push_back(e.get());
  }
#endif

  const int repeat = report.repeat;
  if (!embrees.empty()) {
    // Both builds on every core: raygrid's grid (TBB) and Embree's commit (its own TBB threads).
    std::vector<EmbreeConfig> configs;
    std::vector<BenchRun> runs;
    for (const EmbreeScene* e : embrees) configs.push_back(EmbreeConfig{e});
#ifdef RAYGRID_HAVE_EMBREE
    for (const auto& e : owned)
      runs.push_back([scene = e.get()](BenchResults&) { return TraceTiming{scene->rebuild(), false}; });
#endif
    World& rebuilt = loaded.world;
    const GridSettings settings = opt.scene.gridSettings();
    const TimedPair timed = timeBoth(
        repeat,
        [&](BenchResults&) {
          const auto t0 = std::chrono::steady_clock::now();
          rebuilt.rebuildGrid(settings);
          return TraceTiming{std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), false};
        },
        runs);
    BuildRow& b = report.build;
    b.raygridSeconds = timed.raygridSeconds;
    b.embreeSeconds = timed.embreeSeconds;
    b.runs = timed.runs;
    b.embreeConfig = configs[timed.chosen].label();
    b.embreeTrials = trialsText(configs, timed.trials);
    b.raygridBytes = world.geometryBytes() + world.grid().memoryBytes() + world.shadowGridsBytes();
    // Embree's memory at its smallest: the ISA whose build held the least at its peak.
    const EmbreeScene* least = *std::min_element(embrees.begin(), embrees.end(),
                                                 [](auto* x, auto* y) { return peakBytesOf(x) < peakBytesOf(y); });
    b.embreePeakBytes = peakBytesOf(least);
    b.memoryConfig = isaOf(least);
  }

  const CameraDesc camera = sceneCamera(desc, world.bounds(), double(res.width) / res.height);
  const BenchRays rays = makeBenchRays(world, camera, res.width, res.height, opt.seed);
  report.lightNote = rays.lightNote;
  report.primaryRays = rays.primary.size();
  report.shadowRays = rays.shadow.size();
  report.secondaryRays = rays.secondary.size();
  const BenchRaySet* sets[] = {&rays.primary, &rays.shadow, &rays.secondary};
  std::vector<EmbreeConfig> singleConfigs;
  for (const EmbreeScene* e : embrees) singleConfigs.push_back(EmbreeConfig{e});
  for (int t : opt.threads) {
    const int threads = t <= 0 ? report.nproc : t;
    for (const BenchRaySet* set : sets) {
      if (set->size() == 0) continue;
      BenchRow row;
      row.kind = set->kind;
      row.rays = set->size();
      row.threads = threads;
      const TraversalStats counted = countRaygrid(world, *set);
      row.cellsPerRay = double(counted.cellsVisited) / double(set->size());
      row.testsPerRay = double(counted.primTests) / double(set->size());
      std::vector<BenchRun> runs;
#ifdef RAYGRID_HAVE_EMBREE
      for (const EmbreeConfig& c : singleConfigs)
        runs.push_back([&, c](BenchResults& out) { return traceEmbree(*c.scene, *set, threads, out); });
#endif
      const TimedPair timed = timeBoth(
          repeat, [&](BenchResults& out) { return traceRaygrid(world, *set, threads, out); }, runs);
      finishRow(row, world, *set, singleConfigs, timed);
      const BenchResults& ours = timed.ours;
      const BenchResults& theirs = timed.theirs;
      for (std::size_t i = 0, shown = 0; report.havePeer && i < set->size() && int(shown) < opt.dump; ++i)
        if (countDisagreements({ours[i]}, {theirs[i]})) {
          ++shown;
          const Ray& ray = set->rays[i];
          // Nearest hits of all three, whatever the set's kind, so that the primitives can be compared.
          const auto brute = world.intersectBruteForce(ray, set->tmax[i]);
          std::optional<Hit> peer;
#ifdef RAYGRID_HAVE_EMBREE
          peer = embrees[0]->intersect(ray, set->tmax[i]);
#endif
          // %.17g: primary rays are double (the peer rounds them to float).
          fmt::print(
              "disagree {} #{}: raygrid {:.9g} ({}), embree {:.9g} ({}), brute force t {:.9g} ({}), origin ({:.17g}, "
              "{:.17g}, {:.17g}) dir ({:.17g}, {:.17g}, {:.17g}) tmax {:.9g}\n",
              benchRayKindName(set->kind), i, ours[i], primName(world.intersect(ray, set->tmax[i])), theirs[i],
              primName(peer), brute ? brute->t : kInfinity, primName(brute), ray.origin.x, ray.origin.y, ray.origin.z,
              ray.dir.x, ray.dir.y, ray.dir.z, set->tmax[i]);
        }
      report.rows.push_back(row);
      if (set->kind != BenchRayKind::Secondary)
        for (int lanes : {8, 16})
          report.rows.push_back(packetRow(world, embrees, *set, res.width, res.height, lanes, threads, repeat, ours));
    }
  }
  printReport(report);
  if (!opt.json.empty()) writeJson(report, opt.json);
  for (const BenchRow& row : report.rows)
    if (row.packetMismatch) return 4;
  for (const BenchRow& row : report.rows)
    if (report.havePeer && row.rays && double(row.disagree) / double(row.rays) > kMaxDisagreement) return 3;
  return 0;
}

}  // namespace

void registerBenchCommand(CLI::App& app, int& exitCode) {
  auto* cmd = app.add_subcommand("bench", kBenchSummary);
  auto opt = std::make_shared<BenchOptions>();
  addSceneOptions(*cmd, opt->scene);
  addResolutionOption(*cmd, opt->resolution, "one primary ray per pixel centre (default 1024x1024)");
  cmd->add_option("--threads", opt->threads, "thread counts to measure, comma-separated (0 = every core)")
      ->delimiter(',')
      ->default_str("1,0");
  cmd->add_option("--peer", opt->peer, "embree, or none for raygrid alone")->default_val("embree");
  cmd->add_option("--json", opt->json, "also write the results as JSON to this file");
  cmd->add_option("--repeat", opt->repeat,
                  "timed runs of each peer per line, and of each build; the best of each peer counts")
      ->default_val(3)
      ->check(CLI::Range(1, 100));
  cmd->add_option("--seed", opt->seed, "seed of the secondary rays' directions")->default_val(1);
  cmd->add_option("--dump-disagreements", opt->dump,
                  "print up to this many rays of each set on which the peers disagree")
      ->default_val(0);
  cmd->callback([opt, &exitCode] {
    try {
      exitCode = runBench(*opt);
    } catch (const std::exception& e) {
      fmt::print(stderr, "raygrid bench: error: {}\n", e.what());
      exitCode = 1;
    }
  });
}

}  // namespace raygrid
