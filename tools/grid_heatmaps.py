#!/usr/bin/env python3
# Draws docs/grid.md's heatmaps: one view of an SPD scene at three grid resolutions side by side,
# the grid cells visited (top row) and the primitives tested (bottom row) by each pixel's eye ray,
# on one colour scale per row, titled with the mean per ray. Needs gnuplot (tools/setup.sh).
#
# usage: tools/grid_heatmaps.py [--build build] [--scene ../shared/scenes/spd/teapot_size12.nff.xz]
#                               [--grids 4,auto,128] [--res 256] [--out docs/images/grid-heatmaps.png]
import argparse
import math
import os
import re
import struct
import subprocess
import sys
import tempfile


def read_pfm(path):
    """The first channel of a colour PFM, row by row (the order does not matter here)."""
    with open(path, "rb") as f:
        data = f.read()
    header = data.split(maxsplit=4)
    if header[0] != b"PF":
        sys.exit(f"{path}: not a colour PFM")
    w, h, scale = int(header[1]), int(header[2]), float(header[3])
    body = data[len(data) - 12 * w * h:]
    fmt = ("<" if scale < 0 else ">") + "f" * (3 * w * h)
    return list(struct.unpack(fmt, body))[0::3]


def render(args, grid, aov, out, top=None):
    cmd = [os.path.join(args.build, "raygrid"), "render", args.scene, "--res", str(args.res), "--grid", grid,
           "--aov", aov, "--stats", "-q", "-o", out]
    if top is not None:
        cmd += ["--aov-max", str(top)]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: failed\n{run.stderr}")
    mean = float(re.search(r"per ray: min \S+, max \S+, mean (\S+) over", run.stderr).group(1))
    resolution = re.search(r"stats: grid (\S+) \((\d+) cells\)", run.stderr)
    return mean, resolution.group(1), int(resolution.group(2))


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--build", default="build")
    p.add_argument("--scene", default="../shared/scenes/spd/teapot_size12.nff.xz")
    p.add_argument("--grids", default="4,auto,128")
    p.add_argument("--res", type=int, default=256)
    p.add_argument("--out", default="docs/images/grid-heatmaps.png")
    args = p.parse_args()
    grids = args.grids.split(",")
    tmp = tempfile.mkdtemp(prefix="grid_heatmaps_")

    # Counts first (PFM holds them as numbers), for a scale shared by the three pictures of a row:
    # the 99.5th percentile of all their pixels, so that a few rays that graze many cells do not
    # darken everything else (those are drawn in the top colour).
    panels, tops = {}, {}
    for aov in ("cells", "tests"):
        values = []
        for g in grids:
            pfm = os.path.join(tmp, f"{aov}-{g}.pfm")
            panels[aov, g] = render(args, g, aov, pfm)
            values += read_pfm(pfm)
        values.sort()
        tops[aov] = max(1, math.ceil(values[int(0.995 * (len(values) - 1))]))
    for aov in ("cells", "tests"):
        for g in grids:
            render(args, g, aov, os.path.join(tmp, f"{aov}-{g}.png"), tops[aov])

    scene = os.path.basename(args.scene).split(".")[0]
    plot = [f"set terminal png size {3 * (args.res + 40)},{2 * (args.res + 60) + 50} font ',10' noenhanced",
            f"set output '{args.out}'", "unset border; unset tics; unset key; set size ratio -1",
            f"set multiplot layout 2,3 margins 0.01,0.99,0.01,0.86 spacing 0.02,0.09 title "
            f"\"{scene} at {args.res}x{args.res}, per eye ray, dark blue 0 to yellow: cells visited (top) 0 to "
            f"{tops['cells']},\\nprimitives tested (bottom) 0 to {tops['tests']}\""]
    for aov, noun in (("cells", "cells visited"), ("tests", "primitives tested")):
        for g in grids:
            mean, resolution, cells = panels[aov, g]
            plot.append(f"set title \"grid {resolution} ({cells} cells)\\n{mean:.2f} {noun} per ray\"")
            plot.append(f"plot '{os.path.join(tmp, aov + '-' + g + '.png')}' binary filetype=png with rgbimage")
    plot.append("unset multiplot")
    subprocess.run(["gnuplot"], input="\n".join(plot) + "\n", text=True, check=True)
    print(f"wrote {args.out}")
    for aov in ("cells", "tests"):
        for g in grids:
            mean, resolution, cells = panels[aov, g]
            print(f"{aov}\tgrid {g}\t{resolution}\t{cells} cells\tmean {mean:.3f} per ray")


if __name__ == "__main__":
    main()
