// The 'bench' subcommand: raygrid's World against Embree 3 on identical primary, shadow and
// secondary ray sets, one thread and all threads, interleaved, with the rays they disagree on.
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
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

// One measured line: a ray kind at a thread count, best of the repetitions for each peer.
struct BenchRow {
  BenchRayKind kind = BenchRayKind::Primary;
  bool packets = false;            // 8 consecutive rays per query, for both peers
  bool embreeCoherent = false;     // packets: the context flag of Embree's faster run
  std::size_t packetMismatch = 0;  // packets: rays whose raygrid answer differs from its single-ray one
  std::size_t rays = 0;
  int threads = 1;
  bool cpuTime = false;
  double raygridSeconds = 0, embreeSeconds = 0;  // embreeSeconds 0: no peer
  std::size_t disagree = 0;
  BenchArbitration judged;                  // which peer the brute force says is wrong, on disagreeing rays
  double cellsPerRay = 0, testsPerRay = 0;  // raygrid's grid, from an untimed pass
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

struct BenchReport {
  std::string machine, scene, when, layout, lightNote, gridRes, simd;
  int width = 0, height = 0, nproc = 1, repeat = 1;
  std::size_t triangles = 0, spheres = 0, cones = 0, planes = 0;
  double worldSeconds = 0, gridSeconds = 0, embreeSeconds = 0;
  std::size_t raygridBytes = 0, gridBytes = 0, embreeBytes = 0;
  bool havePeer = false;
  std::vector<BenchRow> rows;
};

// After a packet line: Embree's flag, and any ray on which raygrid's packet answer is not its
// single-ray one (there must be none: that is a bug, and the exit status says so).
std::string packetNote(const BenchRow& row) {
  if (!row.packets) return "";
  std::string note = row.embreeSeconds > 0 ? (row.embreeCoherent ? "  coherent" : "  incoherent") : "";
  if (row.packetMismatch) note += fmt::format("  PACKETS DIFFER FROM SINGLE RAYS ON {} RAYS", row.packetMismatch);
  return note;
}

std::string rowName(const BenchRow& row) { return std::string(benchRayKindName(row.kind)) + (row.packets ? "8" : ""); }

void printReport(const BenchReport& r) {
  fmt::print("machine: {}, nproc {}\n", r.machine, r.nproc);
  fmt::print("scene: {} ({} triangles, {} spheres, {} cones, {} planes), image {}x{}\n", r.scene, r.triangles,
             r.spheres, r.cones, r.planes, r.width, r.height);
  fmt::print("{}\n", r.lightNote);
  fmt::print(
      "build: raygrid world {:.3f} s (TBB, up to {} threads; grid {} in {:.3f} s), {:.1f} MiB (grid {:.1f} MiB)\n",
      r.worldSeconds, r.nproc, r.gridRes, r.gridSeconds, mib(r.raygridBytes), mib(r.gridBytes));
  fmt::print("raygrid triangle tests: {}\n", r.simd);
  if (r.havePeer) {
    fmt::print("build: embree {:.3f} s (its own TBB threads, up to {}), {:.1f} MiB (memory monitor)\n", r.embreeSeconds,
               r.nproc, mib(r.embreeBytes));
    fmt::print("{}\n", r.layout);
  } else {
    fmt::print("peer: none (raygrid alone{})\n",
#ifdef RAYGRID_HAVE_EMBREE
               ", --peer none"
#else
               "; built without Embree"
#endif
    );
  }
  if (r.havePeer) fmt::print("geometry and rays: rounded to float for both peers, so that both trace the same scene\n");
  fmt::print("timing: best of {}; 1 thread = thread CPU time, more = wall time; peers interleaved\n", r.repeat);
  fmt::print(
      "packets (primary8, shadow8): 8 consecutive rays of the set per call, raygrid World::intersect8/occluded8{}\n",
      r.havePeer ? ", Embree rtcIntersect8/rtcOccluded8 timed with both context flags, the faster counting (flag "
                   "after the line)"
                 : "");
  fmt::print(
      "disagree: hit against miss, or t beyond 1e-4 relative; 'wrong rg/em': of the disagreeing rays (up to {}), "
      "those on which raygrid / Embree differ from the double brute force by the same rule\n",
      kMaxJudged);
  fmt::print("{:<10} {:>9} {:>7} {:>14} {:>14} {:>16} {:>10} {:>9} {:>13} {:>11}\n", "rays", "count", "threads",
             "raygrid Mray/s", "embree Mray/s", "time rg/embree", "disagree", "share", "wrong rg/em", "cells/tests");
  for (const BenchRow& row : r.rows) {
    const double share = row.rays ? double(row.disagree) / double(row.rays) : 0.0;
    if (r.havePeer)
      fmt::print("{:<10} {:>9} {:>7} {:>14.3f} {:>14.3f} {:>16.3f} {:>10} {:>8.4f}% {:>13} {:>5.1f}/{:<5.1f}{}\n",
                 rowName(row), row.rays, row.threads, mrays(row.rays, row.raygridSeconds),
                 mrays(row.rays, row.embreeSeconds),
                 row.embreeSeconds > 0 ? row.raygridSeconds / row.embreeSeconds : 0.0, row.disagree, 100 * share,
                 fmt::format("{}/{}", row.judged.raygridWrong, row.judged.peerWrong), row.cellsPerRay, row.testsPerRay,
                 share > kMaxDisagreement ? "  OVER 0.05 %: check before trusting these numbers" : "", packetNote(row));
    else
      fmt::print("{:<10} {:>9} {:>7} {:>14.3f} {:>14} {:>16} {:>10} {:>9} {:>13} {:>5.1f}/{:<5.1f}{}\n", rowName(row),
                 row.rays, row.threads, mrays(row.rays, row.raygridSeconds), "-", "-", "-", "-", "-", row.cellsPerRay,
                 row.testsPerRay, packetNote(row));
  }
}

void writeJson(const BenchReport& r, const std::string& path) {
  std::string out;
  auto f = std::back_inserter(out);
  fmt::format_to(f, "{{\n  \"machine\": {}, \"nproc\": {}, \"date\": {},\n", jsonString(r.machine), r.nproc,
                 jsonString(r.when));
  fmt::format_to(f,
                 "  \"scene\": {}, \"triangles\": {}, \"spheres\": {}, \"cones\": {}, \"planes\": {}, \"width\": {}, "
                 "\"height\": {},\n",
                 jsonString(r.scene), r.triangles, r.spheres, r.cones, r.planes, r.width, r.height);
  fmt::format_to(f, "  \"grid\": {}, \"raygrid_build_s\": {:.6f}, \"grid_build_s\": {:.6f}, \"raygrid_bytes\": {},\n",
                 jsonString(r.gridRes), r.worldSeconds, r.gridSeconds, r.raygridBytes);
  fmt::format_to(f, "  \"raygrid_simd\": {},\n", jsonString(r.simd));
  fmt::format_to(f, "  \"peer\": {}, \"embree_build_s\": {:.6f}, \"embree_bytes\": {}, \"repeat\": {},\n",
                 r.havePeer ? "\"embree\"" : "null", r.embreeSeconds, r.embreeBytes, r.repeat);
  fmt::format_to(f, "  \"results\": [\n");
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const BenchRow& row = r.rows[i];
    fmt::format_to(
        f,
        "    {{\"kind\": \"{}\", \"rays\": {}, \"threads\": {}, \"raygrid_s\": {:.6f}, \"embree_s\": {:.6f}, "
        "\"raygrid_mrays\": {:.4f}, \"embree_mrays\": {:.4f}, \"ratio\": {:.4f}, \"disagree\": {}, "
        "\"judged\": {}, \"raygrid_wrong\": {}, \"embree_wrong\": {}, \"cells_per_ray\": {:.3f}, "
        "\"tests_per_ray\": {:.3f}{}}}{}\n",
        rowName(row), row.rays, row.threads, row.raygridSeconds, row.embreeSeconds, mrays(row.rays, row.raygridSeconds),
        mrays(row.rays, row.embreeSeconds), row.embreeSeconds > 0 ? row.raygridSeconds / row.embreeSeconds : 0.0,
        row.disagree, row.judged.judged, row.judged.raygridWrong, row.judged.peerWrong, row.cellsPerRay,
        row.testsPerRay,
        row.packets
            ? fmt::format(", \"packet\": {}, \"packet_single_mismatch\": {}, \"embree_flag\": {}",
                          int(Grid::kPacketSize), row.packetMismatch,
                          row.embreeSeconds > 0 ? (row.embreeCoherent ? "\"coherent\"" : "\"incoherent\"") : "null")
            : std::string(),
        i + 1 < r.rows.size() ? "," : "");
  }
  fmt::format_to(f, "  ]\n}}\n");
  writeFileAtomically(path, out, "bench: JSON file '" + path + "'");
}

// The packet line of a set: raygrid's packets, and Embree's with each context flag, interleaved in
// every repetition; `single` is raygrid's single-ray answers, which the packets must repeat.
BenchRow packetRow(const World& world, const EmbreeScene* embree, const BenchRaySet& set, int threads, int repeat,
                   const BenchResults& single) {
  BenchRow row;
  row.kind = set.kind;
  row.packets = true;
  row.rays = set.size();
  row.threads = threads;
  const TraversalStats counted = countRaygrid(world, set, true);
  row.cellsPerRay = double(counted.cellsVisited) / double(set.size());
  row.testsPerRay = double(counted.primTests) / double(set.size());
  BenchResults ours, theirs, incoherent;
  double coherentSeconds = 0, incoherentSeconds = 0;
  for (int k = 0; k < repeat; ++k) {
    const TraceTiming a = traceRaygridPackets(world, set, threads, ours);
    row.cpuTime = a.cpuTime;
    row.raygridSeconds = k == 0 ? a.seconds : std::min(row.raygridSeconds, a.seconds);
#ifdef RAYGRID_HAVE_EMBREE
    if (embree) {
      const TraceTiming b = traceEmbreePackets(*embree, set, threads, true, theirs);
      const TraceTiming c = traceEmbreePackets(*embree, set, threads, false, incoherent);
      coherentSeconds = k == 0 ? b.seconds : std::min(coherentSeconds, b.seconds);
      incoherentSeconds = k == 0 ? c.seconds : std::min(incoherentSeconds, c.seconds);
    }
#endif
  }
  for (std::size_t i = 0; i < ours.size(); ++i)
    row.packetMismatch += std::bit_cast<std::uint64_t>(ours[i]) != std::bit_cast<std::uint64_t>(single[i]);
  if (embree) {
    row.embreeCoherent = coherentSeconds <= incoherentSeconds;
    row.embreeSeconds = std::min(coherentSeconds, incoherentSeconds);
    const BenchResults& peer = row.embreeCoherent ? theirs : incoherent;
    row.disagree = countDisagreements(ours, peer);
    row.judged = arbitrate(world, set, ours, peer, kMaxJudged);
  }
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
  report.when = isoNow();
  report.width = res.width;
  report.height = res.height;
  report.repeat = std::max(1, opt.repeat);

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
  report.raygridBytes = world.geometryBytes() + world.grid().memoryBytes();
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

#ifdef RAYGRID_HAVE_EMBREE
  std::unique_ptr<EmbreeScene> embree;
  if (opt.peer == "embree") {
    embree = std::make_unique<EmbreeScene>(world);
    report.havePeer = true;
    report.embreeSeconds = embree->buildSeconds();
    report.embreeBytes = embree->memoryBytes();
    report.layout = embree->layout().note;
  }
#endif

  const EmbreeScene* embreePtr = nullptr;
#ifdef RAYGRID_HAVE_EMBREE
  embreePtr = embree.get();
#endif
  const CameraDesc camera = sceneCamera(desc, world.bounds(), double(res.width) / res.height);
  const BenchRays rays = makeBenchRays(world, camera, res.width, res.height, opt.seed);
  report.lightNote = rays.lightNote;
  const BenchRaySet* sets[] = {&rays.primary, &rays.shadow, &rays.secondary};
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
      BenchResults ours, theirs;
      for (int k = 0; k < report.repeat; ++k) {
        // Interleaved: the machine's speed drifts, so each repetition times both peers back to back.
        const TraceTiming a = traceRaygrid(world, *set, threads, ours);
        row.cpuTime = a.cpuTime;
        row.raygridSeconds = k == 0 ? a.seconds : std::min(row.raygridSeconds, a.seconds);
#ifdef RAYGRID_HAVE_EMBREE
        if (embree) {
          const TraceTiming b = traceEmbree(*embree, *set, threads, theirs);
          row.embreeSeconds = k == 0 ? b.seconds : std::min(row.embreeSeconds, b.seconds);
        }
#endif
      }
      if (report.havePeer) {
        row.disagree = countDisagreements(ours, theirs);
        row.judged = arbitrate(world, *set, ours, theirs, kMaxJudged);
      }
      for (std::size_t i = 0, shown = 0; report.havePeer && i < set->size() && int(shown) < opt.dump; ++i)
        if (countDisagreements({ours[i]}, {theirs[i]})) {
          ++shown;
          const Ray& ray = set->rays[i];
          // Nearest hits of all three, whatever the set's kind, so that the primitives can be compared.
          const auto brute = world.intersectBruteForce(ray, set->tmax[i]);
          std::optional<Hit> peer;
#ifdef RAYGRID_HAVE_EMBREE
          peer = embree->intersect(ray, set->tmax[i]);
#endif
          // %.9g gives floats back exactly: the rays are float.
          fmt::print(
              "disagree {} #{}: raygrid {:.9g} ({}), embree {:.9g} ({}), brute force t {:.9g} ({}), origin ({:.9g}, "
              "{:.9g}, {:.9g}) dir ({:.9g}, {:.9g}, {:.9g}) tmax {:.9g}\n",
              benchRayKindName(set->kind), i, ours[i], primName(world.intersect(ray, set->tmax[i])), theirs[i],
              primName(peer), brute ? brute->t : kInfinity, primName(brute), ray.origin.x, ray.origin.y, ray.origin.z,
              ray.dir.x, ray.dir.y, ray.dir.z, set->tmax[i]);
        }
      report.rows.push_back(row);
      if (set->kind != BenchRayKind::Secondary)
        report.rows.push_back(packetRow(world, embreePtr, *set, threads, report.repeat, ours));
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
  auto* cmd = app.add_subcommand("bench", "time raygrid against Embree on primary, shadow and secondary rays");
  auto opt = std::make_shared<BenchOptions>();
  addSceneOptions(*cmd, opt->scene);
  addResolutionOption(*cmd, opt->resolution, "one primary ray per pixel centre (default 1024x1024)");
  cmd->add_option("--threads", opt->threads, "thread counts to measure, comma-separated (0 = every core)")
      ->delimiter(',')
      ->default_str("1,0");
  cmd->add_option("--peer", opt->peer, "embree, or none for raygrid alone")->default_val("embree");
  cmd->add_option("--json", opt->json, "also write the results as JSON to this file");
  cmd->add_option("--repeat", opt->repeat, "repetitions; the best time of each peer counts")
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
