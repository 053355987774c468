#!/usr/bin/env python3
# Turns the results of tools/spd-bench.sh (one `raygrid bench --json` file per SPD scene) and of
# tools/spd-povray.sh (a TSV of render times) into tables inside docs/performance.md and a plot.
#
# usage: spd_report.py bench  RESULTS_DIR PERFORMANCE_MD PLOT_PNG RES REPEAT
#        spd_report.py povray RESULTS_TSV PERFORMANCE_MD
# Each mode rewrites only its own section, between <!-- NAME:begin --> and <!-- NAME:end -->.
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
    machine = f"{runs[0]['machine']}, nproc {runs[0]['nproc']}"
    date = min(d["date"] for d in runs)
    lines = [
        "## SPD: raygrid against Embree 3 (`tools/spd-bench.sh`)",
        "",
        f"Machine: {machine}. Run: {date}. {res}x{res} primary rays (pixel centres), one shadow ray to the "
        f"first light and one cosine secondary ray per primary hit; best of {repeat} interleaved repetitions; "
        "1 thread = thread CPU time, more threads = wall time. Embree 3.13 (Debian), default build quality, "
        "`rtcIntersect1`/`rtcOccluded1` (packets: below each table). Ratio = raygrid time / Embree time (lower is better; < 1 means raygrid "
        "is faster). `disagree` = largest share of rays, over the three kinds, on which the two differ (hit vs miss "
        "or t beyond 1e-4 relative); after the slash, the largest share on which raygrid differs from the double "
        "brute force by the same rule (judged on up to 2000 disagreeing rays per kind). Geometry and rays are "
        "rounded to float for both peers, so both trace the same scene. " + simd_note(runs),
        "",
    ]
    geo, default_geo, packet_geo = {}, {}, {}
    for threads in thread_counts:
        lines += [
            f"### {threads} thread{'s' if threads > 1 else ''}",
            "",
            "| scene | primitives | grid | build s rg / em | MiB rg / em | primary Mrays/s rg / em (ratio) "
            "| shadow Mrays/s rg / em (ratio) | secondary Mrays/s rg / em (ratio) | disagree |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        ratios = {"primary": [], "shadow": [], "secondary": []}
        default_ratios = {"primary": [], "shadow": [], "secondary": []}
        for d in runs:
            cells, worst, worst_raygrid = [], 0.0, 0.0
            for kind in ("primary", "shadow", "secondary"):
                r = row_of(d, kind, threads)
                if r is None:
                    cells.append("-")
                    continue
                ratios[kind].append(r["ratio"])
                if d["name"] in DEFAULT_SIZES:
                    default_ratios[kind].append(r["ratio"])
                worst = max(worst, r["disagree"] / r["rays"] if r["rays"] else 0)
                worst_raygrid = max(worst_raygrid, r.get("raygrid_wrong", 0) / r["rays"] if r["rays"] else 0)
                cells.append(f"{r['raygrid_mrays']:.2f} / {r['embree_mrays']:.2f} ({r['ratio']:.2f})")
            prims = d["triangles"] + d["spheres"] + d["planes"]
            lines.append(
                f"| {d['name']} | {prims:,} | {d['grid']} | {d['raygrid_build_s']:.2f} / {d['embree_build_s']:.2f} "
                f"| {d['raygrid_bytes'] / 2**20:.1f} / {d['embree_bytes'] / 2**20:.1f} | " + " | ".join(cells)
                + f" | {100 * worst:.3f} % / {100 * worst_raygrid:.3f} % |"
            )
        geo[threads] = {k: geomean(v) for k, v in ratios.items()}
        default_geo[threads] = ({k: geomean(v) for k, v in default_ratios.items()}, len(default_ratios["primary"]))
        g = geo[threads]
        dg, dn = default_geo[threads]
        lines += ["", f"Geometric mean of the time ratio raygrid/Embree, {threads} thread(s), all {len(runs)} files: "
                  f"primary {g['primary']:.2f}, shadow {g['shadow']:.2f}, secondary {g['secondary']:.2f}; "
                  f"the {dn} default-size scenes: primary {dg['primary']:.2f}, shadow {dg['shadow']:.2f}, "
                  f"secondary {dg['secondary']:.2f}.", ""]
        packet_lines, packet_geo[threads] = packet_table(runs, threads)
        lines += packet_lines
    lines += ["![Mrays/s against primitive count, 1 thread](images/spd-mrays.png)", ""]
    replace_section(md, "spd-bench", "\n".join(lines))
    if png != "-":
        plot(runs, png, res, results_dir)
    g = geo.get(1) or geo[thread_counts[0]]
    dg, dn = default_geo.get(1) or default_geo[thread_counts[0]]
    pg = packet_geo.get(1) or packet_geo[thread_counts[0]]
    if pg:
        (pa, pn), (pd, pdn) = pg
        print(f"packets of 8 (1 thread): geomean time ratio raygrid/embree, all {pn} files: primary "
              f"{pa['primary']:.2f}, shadow {pa['shadow']:.2f}" + (
                  f"; default-size scenes ({pdn}): primary {pd['primary']:.2f}, shadow {pd['shadow']:.2f}"
                  if pdn else ""))
    if dn:
        print(f"default-size scenes ({dn}): geomean time ratio raygrid/embree (1 thread): primary "
              f"{dg['primary']:.2f}, shadow {dg['shadow']:.2f}, secondary {dg['secondary']:.2f}")
    print(f"geomean time ratio raygrid/embree (1 thread): primary {g['primary']:.2f}, "
          f"shadow {g['shadow']:.2f}, secondary {g['secondary']:.2f}")


def packet_table(runs, threads):
    """The packet lines (primary8, shadow8) beside the single-ray ones, and their geometric means
    ((all, count), (default sizes, count)); ([], None) when the runs have no packet lines."""
    if not any(row_of(d, "primary8", threads) for d in runs):
        return [], None
    flags = sorted({r.get("embree_flag") for d in runs for r in d["results"] if r.get("packet") and r.get("embree_flag")})
    lines = [
        f"Packets, {threads} thread{'s' if threads > 1 else ''}: 8 consecutive rays of each set per call (the sets are "
        "in pixel order), raygrid `World::intersect8`/`occluded8` against Embree `rtcIntersect8`/`rtcOccluded8`, "
        "Embree timed with both context flags and the faster one counted (flags that won: "
        + (", ".join(f"`{f}`" for f in flags) or "none") + "). Mrays/s: raygrid packets / raygrid single / Embree "
        "packets / Embree single; ratio = raygrid packets / Embree packets, in time.",
        "",
        "| scene | primary Mrays/s rg8 / rg1 / em8 / em1 (ratio) | shadow Mrays/s rg8 / rg1 / em8 / em1 (ratio) "
        "| Embree flag primary / shadow | packets = single rays |",
        "|---|---|---|---|---|",
    ]
    ratios = {"primary": [], "shadow": []}
    default_ratios = {"primary": [], "shadow": []}
    for d in runs:
        cells, flag, same = [], [], True
        for kind in ("primary", "shadow"):
            p, one = row_of(d, kind + "8", threads), row_of(d, kind, threads)
            if p is None or one is None:
                cells.append("-")
                flag.append("-")
                continue
            ratios[kind].append(p["ratio"])
            if d["name"] in DEFAULT_SIZES:
                default_ratios[kind].append(p["ratio"])
            same = same and p.get("packet_single_mismatch", 0) == 0
            cells.append(f"{p['raygrid_mrays']:.2f} / {one['raygrid_mrays']:.2f} / {p['embree_mrays']:.2f} / "
                         f"{one['embree_mrays']:.2f} ({p['ratio']:.2f})")
            flag.append(p.get("embree_flag") or "-")
        lines.append(f"| {d['name']} | " + " | ".join(cells) + f" | {' / '.join(flag)} | {'yes' if same else 'NO'} |")
    all_geo = {k: geomean(v) for k, v in ratios.items()}
    default_geo = {k: geomean(v) for k, v in default_ratios.items()}
    lines += ["", f"Geometric mean of the packets' time ratio raygrid/Embree, {threads} thread(s), all "
              f"{len(ratios['primary'])} files: primary {all_geo['primary']:.2f}, shadow {all_geo['shadow']:.2f}; "
              f"the {len(default_ratios['primary'])} default-size scenes: primary {default_geo['primary']:.2f}, "
              f"shadow {default_geo['shadow']:.2f}.", ""]
    return lines, ((all_geo, len(ratios["primary"])), (default_geo, len(default_ratios["primary"])))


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
