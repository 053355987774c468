#!/usr/bin/env bash
# Runs `raygrid bench` (raygrid against Embree 3, interleaved inside each run) over the whole SPD
# set and writes the table, the geometric-mean ratios and docs/images/spd-mrays.png.
#
# usage: tools/spd-bench.sh [--res N] [--repeat K] [--threads LIST] [--build DIR] [--only REGEX] [--defaults]
#   --res N        primary rays per axis (default 1024: 1024x1024 pixel-centre rays)
#   --repeat K     timed runs of each peer per measurement, best counts (default 3)
#   --threads LIST thread counts (default 1,0; 0 = all cores)
#   --build DIR    build directory holding the raygrid binary (default build-bench)
#   --only REGEX   only scenes whose file name matches
#   --defaults     only the seven default-size scenes (the set the targets are stated on)
# Not part of CI: the full set at 1024² takes several minutes. Run it on an idle machine: each
# scene's load average goes into its results and the report.
set -euo pipefail
cd "$(dirname "$0")/.."

res=1024 repeat=3 threads=1,0 build=build-bench only=.
while [ $# -gt 0 ]; do
  case "$1" in
    --res) res=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --defaults) only='^(balls_size4|gears_size4|mount_size6|rings_size7|teapot_size6|tetra_size6|tree_size11)$'; shift ;;
    *) echo "spd-bench: unknown argument $1" >&2; exit 2 ;;
  esac
done

spd=../shared/scenes/spd
[ -d "$spd" ] || { echo "spd-bench: $spd is absent" >&2; exit 1; }
tools/apt-install.sh spd-bench gnuplot-nox python3
# Always (re)build: an incremental build is quick, and a stale binary would measure old code.
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DRAYGRID_VIEWER=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target raygrid_cli >/dev/null

out=out/spd-bench
mkdir -p "$out" docs/images
rm -f "$out"/*.json "$out"/*.txt
# Families in order of size, so the plot's lines and the table read naturally.
scenes=$(ls "$spd"/*.nff "$spd"/*.nff.xz | sort -t_ -k1,1 -k2,2V)
for s in $scenes; do
  name=$(basename "$s"); name=${name%.xz}; name=${name%.nff}
  echo "$name" | grep -Eq "$only" || continue
  echo "spd-bench: $name (load average $(cut -d' ' -f1-3 /proc/loadavg))" >&2
  "$build/raygrid" bench "$s" --res "$res" --threads "$threads" --repeat "$repeat" --json "$out/$name.json" \
    | tee "$out/$name.txt" || echo "spd-bench: $name: bench exited with $?" >&2
done

python3 bench/spd_report.py bench "$out" docs/performance.md docs/images/spd-mrays.png "$res" "$repeat"
