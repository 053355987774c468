#!/usr/bin/env python3
# Turns the results of tools/spd-bench.sh (one `raygrid bench --json` file per SPD scene) and of
# tools/spd-povray.sh (a TSV of render times) into tables inside docs/performance.md and a plot.
#
# usage: spd_report.py bench  RESULTS_DIR PERFORMANCE_MD PLOT_PNG RES REPEAT
#        spd_report.py povray RESULTS_TSV PERFORMANCE_MD
# Each mode rewrites only its own sections, between <!-- NAME:begin --> and <!-- NAME:end -->:
# bench writes spd-bench (the ray tables) and spd-build (build and memory against Embree).
# PLOT_PNG "-" leaves the plot out (gnuplot is then not needed); its data file goes to RESULTS_DIR.
import datetime
import glob
import json
import math
import os
import re
import subprocess
import sys

FAMILIES = ["teapot", "tetra", "balls"]
# The size each SPD program writes by default (../shared/scenes/spd/README.md): the set the
# targets are stated on. The other sizes show how each family scales.
DEFAULT_SIZES = {"balls_size4", "gears_size4", "mount_size6", "rings_size7", "teapot_size6", "tetra_size6",
                 "tree_size11"}


def replace_section(path, name, text):
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    body = open(path).read() if os.path.exists(path) else "# raygrid performance\n"
    block = f"{begin}\n{text.rstrip()}\n{end}"
    if begin in body and end in body:
        body = re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: block, body, flags=re.S)
    else:
        body = body.rstrip() + "\n\n" + block + "\n"
    with open(path, "w") as f:
        f.write(body if body.endswith("\n") else body + "\n")


def geomean(values):
    values = [v for v in values if v > 0]
    return math.exp(sum(math.log(v) for v in values) / len(values)) if values else float("nan")


def simd_note(runs):
    notes = {d.get("raygrid_simd", "") for d in runs}
    if any("AVX" in n for n in notes):
        return ("raygrid's triangle tests: SSE2 pairs, and AVX fours from the blocks of its most crowded leaves "
                "(chosen at run time; `raygrid bench` prints how many per scene).")
    if any(notes):
        return "raygrid's triangle tests: SSE2 pairs (no AVX blocks in this run)."
    return ""


def scene_key(name):
    family, _, size = name.partition("_size")
    return (family, int(size) if size.isdigit() else 0)


def row_of(result, kind, threads):
    for r in result["results"]:
        if r["kind"] == kind and r["threads"] == threads:
            return r
    return None


KINDS = ("primary", "shadow", "secondary")
PACKET_LINES = ("primary8", "shadow8", "primary16", "shadow16")


def load_range(runs):
    """The 1-minute load averages the runs started at, as 'lo–hi'."""
    loads = []
    for d in runs:
        try:
            loads.append(float(d.get("load_average", "").split(",")[0]))
        except ValueError:
            pass
    if not loads:
        return "not recorded"
    lo, hi = min(loads), max(loads)
    return f"{lo:.2f}" if lo == hi else f"{lo:.2f}–{hi:.2f}"


def ratio_cell(r):
    if r is None:
        return "-"
    if not r.get("embree_s"):
        return f"{r['raygrid_mrays']:.2f} / - (-)"
    return f"{r['raygrid_mrays']:.2f} / {r['embree_mrays']:.2f} ({r['ratio']:.2f})"


def geo_of(runs, kinds, threads):
    """Geometric means of the time ratio per kind: (over all runs, over the default sizes, count of those)."""
    every = {k: [] for k in kinds}
    defaults = {k: [] for k in kinds}
    for d in runs:
        for k in kinds:
            r = row_of(d, k, threads)
            if r is None or not r.get("embree_s"):
                continue
            every[k].append(r["ratio"])
            if d["name"] in DEFAULT_SIZES:
                defaults[k].append(r["ratio"])
    count = sum(1 for d in runs if d["name"] in DEFAULT_SIZES)
    return ({k: geomean(v) for k, v in every.items()}, {k: geomean(v) for k, v in defaults.items()}, count)


def bench(results_dir, md, png, res, repeat):
    runs = []
    for path in glob.glob(os.path.join(results_dir, "*.json")):
        with open(path) as f:
            data = json.load(f)
        data["name"] = os.path.basename(path)[:-5]
        runs.append(data)
    if not runs:
        sys.exit("spd_report: no results in " + results_dir)
    runs.sort(key=lambda d: scene_key(d["name"]))
    thread_counts = sorted({r["threads"] for d in runs for r in d["results"]})
    machine = f"{runs[0]['machine']}, {runs[0]['nproc']} cores"
    date = min(d["date"] for d in runs)
    isas = sorted({isa for d in runs for isa in d.get("embree_isas", [])})
    lines = [
        "## SPD: raygrid against Embree 3 (`tools/spd-bench.sh`)",
        "",
        f"Machine: {machine}; 1-minute load average {load_range(runs)} at the start of each scene. Run: {date}. "
        f"{res}x{res} primary rays from the renderer's camera (pixel centres; double for raygrid, rounded once to "
        "float by Embree), one shadow ray to the first light and one cosine secondary ray per primary hit (exact in "
        f"float for both). Best of {repeat} runs for each peer, interleaved; Embree timed under the faster of its "
        "configurations (ISAs: " + (", ".join(f"`{i}`" for i in isas) or "none") + "; for packets also the two "
        "context flags), chosen by one trial run of each and named per line; 1 thread = thread CPU time, more "
        "threads = wall time. Embree 3.13 (Debian), default build quality, `rtcIntersect1`/`rtcOccluded1`. Ratio "
        "= raygrid time / Embree time (lower is better; < 1 means raygrid is faster). `disagree` = largest share of "
        "rays, over the three kinds, on which the two differ (hit vs miss or t beyond 1e-4 relative); after the "
        "slash, the largest share on which raygrid differs from the double brute force by the same rule (judged on "
        "up to 2000 disagreeing rays per kind). Geometry is rounded to float for both peers. " + simd_note(runs),
        "",
    ]
    geo, packet_geo = {}, {}
    for threads in thread_counts:
        lines += [
            f"### {threads} thread{'s' if threads > 1 else ''}",
            "",
            "| scene | primitives | grid | primary Mrays/s rg / em (ratio) | shadow Mrays/s rg / em (ratio) "
            "| secondary Mrays/s rg / em (ratio) | Embree ISA primary / shadow / secondary | disagree |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for d in runs:
            cells, isa, worst, worst_raygrid = [], [], 0.0, 0.0
            for kind in KINDS:
                r = row_of(d, kind, threads)
                cells.append(ratio_cell(r))
                isa.append((r or {}).get("embree_config") or "-")
                if r and r["rays"]:
                    worst = max(worst, r["disagree"] / r["rays"])
                    worst_raygrid = max(worst_raygrid, r.get("raygrid_wrong", 0) / r["rays"])
            prims = d["triangles"] + d["spheres"] + d["planes"]
            name = f"**{d['name']}**" if d["name"] in DEFAULT_SIZES else d["name"]
            lines.append(f"| {name} | {prims:,} | {d['grid']} | " + " | ".join(cells) + f" | {' / '.join(isa)} "
                         f"| {100 * worst:.3f} % / {100 * worst_raygrid:.3f} % |")
        g, dg, dn = geo[threads] = geo_of(runs, KINDS, threads)
        lines += ["", f"Geometric mean of the time ratio raygrid/Embree, {threads} thread(s), all {len(runs)} files: "
                  f"primary {g['primary']:.2f}, shadow {g['shadow']:.2f}, secondary {g['secondary']:.2f}"
                  + (f"; the {dn} default-size scenes: primary {dg['primary']:.2f}, shadow {dg['shadow']:.2f}, "
                     f"secondary {dg['secondary']:.2f}" if dn and dn < len(runs) else "") + ".", ""]
        packet_lines, packet_geo[threads] = packet_table(runs, threads)
        lines += packet_lines
    lines += ["![Mrays/s against primitive count, 1 thread](images/spd-mrays.png)", ""]
    replace_section(md, "spd-bench", "\n".join(lines))
    build_geo = build_table(runs, md, date)
    if png != "-":
        plot(runs, png, res, results_dir)
    one = 1 if 1 in geo else thread_counts[0]
    g, dg, dn = geo[one]
    if packet_geo.get(one):
        pa, pd, pdn = packet_geo[one]
        for lanes in (8, 16):
            print(f"packets of {lanes} (1 thread): geomean time ratio raygrid/embree, all {len(runs)} files: primary "
                  f"{pa[f'primary{lanes}']:.2f}, shadow {pa[f'shadow{lanes}']:.2f}" + (
                      f"; default-size scenes ({pdn}): primary {pd[f'primary{lanes}']:.2f}, "
                      f"shadow {pd[f'shadow{lanes}']:.2f}" if pdn else ""))
    if build_geo:
        bg, mg, dbg, dmg, dn = build_geo
        print(f"build and memory: geomean ratio raygrid/embree, all {len(runs)} files: build {bg:.2f}, "
              f"memory {mg:.2f}" + (f"; default-size scenes ({dn}): build {dbg:.2f}, memory {dmg:.2f}" if dn else ""))
    if dn:
        print(f"default-size scenes ({dn}): geomean time ratio raygrid/embree (1 thread): primary "
              f"{dg['primary']:.2f}, shadow {dg['shadow']:.2f}, secondary {dg['secondary']:.2f}")
    print(f"geomean time ratio raygrid/embree (1 thread): primary {g['primary']:.2f}, "
          f"shadow {g['shadow']:.2f}, secondary {g['secondary']:.2f}")


def packet_table(runs, threads):
    """The packet lines beside the single-ray ones, and their geometric means (as geo_of gives
    them); ([], None) when the runs have no packet lines."""
    if not any(row_of(d, "primary8", threads) for d in runs):
        return [], None
    lines = [
        f"Packets, {threads} thread{'s' if threads > 1 else ''}: 4×2 pixel blocks, raygrid `World::intersect8`/"
        "`occluded8` against Embree `rtcIntersect8`/`rtcOccluded8`, and 4×4 blocks against `rtcIntersect16`/"
        "`rtcOccluded16` (Embree's AVX-512 kernels; raygrid `World::intersect16`/`occluded16`). Mrays/s rg / em (time ratio); the Embree configuration each line was timed under.",
        "",
        "| scene | primary 4×2 | shadow 4×2 | primary 4×4 | shadow 4×4 | Embree primary 4×2 / shadow 4×2 / "
        "primary 4×4 / shadow 4×4 | packets = single rays |",
        "|---|---|---|---|---|---|---|",
    ]
    for d in runs:
        cells, config, same = [], [], True
        for kind in PACKET_LINES:
            p = row_of(d, kind, threads)
            cells.append(ratio_cell(p))
            config.append((p or {}).get("embree_config") or "-")
            same = same and (p is None or p.get("packet_single_mismatch", 0) == 0)
        name = f"**{d['name']}**" if d["name"] in DEFAULT_SIZES else d["name"]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {' / '.join(config)} | {'yes' if same else 'NO'} |")
    every, defaults, dn = geo_of(runs, PACKET_LINES, threads)
    text = ", ".join(f"{k} {every[k]:.2f}" for k in PACKET_LINES)
    if dn and dn < len(runs):
        text += f"; the {dn} default-size scenes: " + ", ".join(f"{k} {defaults[k]:.2f}" for k in PACKET_LINES)
    lines += ["", f"Geometric mean of the packets' time ratio raygrid/Embree, {threads} thread(s), all {len(runs)} "
              f"files: {text}.", ""]
    return lines, (every, defaults, dn)


def ms(seconds):
    """Milliseconds to three significant digits, without an exponent."""
    x = 1e3 * seconds
    return f"{x:,.0f}" if x >= 100 else f"{x:.3g}"


def build_table(runs, md, date):
    """The build and memory ratios into their own section; their geometric means, or None."""
    built = [d for d in runs if d.get("build") and d["build"].get("embree_commit_s")]
    if not built:
        return None
    lines = [
        f"Builds against Embree (`tools/spd-bench.sh`, {date}): raygrid's grid build (`World::rebuildGrid`) against "
        "Embree's `rtcCommitScene`, both on every core, best of the bench's runs for each, Embree under the faster "
        "ISA by a trial; memory: `World::geometryBytes()` + the grid's `memoryBytes()` + `World::shadowGridsBytes()` "
        "(the shadow rays' grids where something transmits) against the peak of Embree's "
        "memory monitor (its BVH and its copies of the geometry), under the ISA that held least. Targets: build "
        "ratio ≤ 1.5, memory ratio ≤ 1.",
        "",
        "| scene | primitives | raygrid grid ms | Embree commit ms (ISA) | build ratio | raygrid MiB | Embree peak MiB "
        "(ISA) | memory ratio |",
        "|---|---|---|---|---|---|---|---|",
    ]
    builds, memories, default_builds, default_memories = [], [], [], []
    for d in built:
        b = d["build"]
        builds.append(b["ratio"])
        memories.append(b["memory_ratio"])
        if d["name"] in DEFAULT_SIZES:
            default_builds.append(b["ratio"])
            default_memories.append(b["memory_ratio"])
        prims = d["triangles"] + d["spheres"] + d["planes"]
        name = f"**{d['name']}**" if d["name"] in DEFAULT_SIZES else d["name"]
        lines.append(f"| {name} | {prims:,} | {ms(b['raygrid_grid_s'])} | {ms(b['embree_commit_s'])} "
                     f"({b['embree_config']}) | {b['ratio']:.2f} | {b['raygrid_bytes'] / 2**20:.1f} "
                     f"| {b['embree_peak_bytes'] / 2**20:.1f} ({b['memory_config']}) | {b['memory_ratio']:.2f} |")
    bg, mg = geomean(builds), geomean(memories)
    dbg, dmg, dn = geomean(default_builds), geomean(default_memories), len(default_builds)
    lines += ["", f"Geometric mean over {len(built)} files: build ratio {bg:.2f} (largest {max(builds):.2f}), memory "
              f"ratio {mg:.2f} (largest {max(memories):.2f})" + (
                  f"; the {dn} default-size scenes: build {dbg:.2f} (largest {max(default_builds):.2f}), memory "
                  f"{dmg:.2f} (largest {max(default_memories):.2f})" if dn and dn < len(built) else "") + ".", ""]
    replace_section(md, "spd-build", "\n".join(lines))
    return bg, mg, dbg, dmg, dn


def plot(runs, png, res, data_dir):
    data = os.path.join(data_dir, os.path.splitext(os.path.basename(png))[0] + ".dat")
    blocks = []
    for family in FAMILIES:
        rows = []
        for d in runs:
            if scene_key(d["name"])[0] != family:
                continue
            r = row_of(d, "primary", 1)
            if r:
                rows.append(f"{d['triangles'] + d['spheres']} {r['raygrid_mrays']:.4f} {r['embree_mrays']:.4f}")
        blocks.append("\n".join(rows) if rows else "1 0 0")
    with open(data, "w") as f:
        f.write("\n\n\n".join(blocks) + "\n")
    colours = {"teapot": "#c0392b", "tetra": "#2471a3", "balls": "#229954"}
    series = []
    for i, family in enumerate(FAMILIES):
        c = colours[family]
        series.append(f"'{data}' index {i} using 1:2 with linespoints lw 2 pt 7 lc rgb '{c}' title '{family}: raygrid'")
        series.append(f"'{data}' index {i} using 1:3 with linespoints lw 2 pt 6 dt 2 lc rgb '{c}' title '{family}: Embree'")
    script = f"""
set terminal pngcairo size 900,560 font ',11'
set output '{png}'
set logscale x
set xlabel 'primitives (triangles + spheres)'
set ylabel 'primary Mrays/s, 1 thread'
set title 'SPD scenes, {res}x{res} primary rays: raygrid (solid) against Embree 3 (dashed)'
set key outside right
set grid
set yrange [0:*]
plot {', '.join(series)}
"""
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


def povray(tsv, md):
    rows = [line.rstrip("\n").split("\t") for line in open(tsv) if line.strip() and not line.startswith("#")]
    meta = {}
    for line in open(tsv):
        if line.startswith("# "):
            k, _, v = line[2:].partition(": ")
            meta[k] = v.strip()
    lines = [
        "## SPD end to end: raygrid against POV-Ray 3.7 (`tools/spd-povray.sh`)",
        "",
        f"Machine: {meta.get('machine', '?')}. Run: {meta.get('date', '?')}. {meta.get('settings', '')}",
        "",
        "| scene | raygrid wall s | raygrid trace s | POV-Ray wall s | POV-Ray trace s | wall ratio rg/pov | trace ratio rg/pov |",
        "|---|---|---|---|---|---|---|",
    ]
    wr, tr = [], []
    for name, rw, rt, pw, pt in rows:
        rw, rt, pw, pt = map(float, (rw, rt, pw, pt))
        wr.append(rw / pw if pw > 0 else 0)
        tr.append(rt / pt if pt > 0 else 0)
        lines.append(f"| {name} | {rw:.2f} | {rt:.2f} | {pw:.2f} | {pt:.2f} | {wr[-1]:.2f} | {tr[-1]:.2f} |")
    lines += ["", f"Geometric mean ratio raygrid/POV-Ray: wall {geomean(wr):.2f}, trace {geomean(tr):.2f}.", ""]
    replace_section(md, "spd-povray", "\n".join(lines))
    print(f"geomean time ratio raygrid/povray: wall {geomean(wr):.2f}, trace {geomean(tr):.2f}")


if __name__ == "__main__":
    if len(sys.argv) >= 7 and sys.argv[1] == "bench":
        bench(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6])
    elif len(sys.argv) >= 4 and sys.argv[1] == "povray":
        povray(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__ or "usage: spd_report.py bench|povray ...")
