#!/usr/bin/env bash
# Renders the default-size SPD scenes end to end with raygrid and with POV-Ray 3.7 at 512²,
# 1 sample per pixel, hard shadows, depth 5, 2 threads, interleaved, and writes the wall and
# trace-only times into docs/performance.md. Images are kept in out/spd-povray/ for comparison.
#
# usage: tools/spd-povray.sh [--res N] [--repeat K] [--build DIR]
# Not part of CI. POV-Ray's depth limit is its default max_trace_level, 5 (the SPD files set none).
set -euo pipefail
cd "$(dirname "$0")/.."

res=512 repeat=2 build=build-bench threads=2
while [ $# -gt 0 ]; do
  case "$1" in
    --res) res=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "spd-povray: unknown argument $1" >&2; exit 2 ;;
  esac
done

spd=../shared/scenes/spd
[ -d "$spd/pov" ] || { echo "spd-povray: $spd/pov is absent" >&2; exit 1; }
tools/apt-install.sh spd-povray povray python3 xz-utils
# Always (re)build: an incremental build is quick, and a stale binary would measure old code.
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DRAYGRID_VIEWER=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target raygrid_cli >/dev/null

out=out/spd-povray
mkdir -p "$out"
tsv=$out/times.tsv
{
  echo "# machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), nproc $(nproc)"
  echo "# date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "# settings: ${res}x${res}, 1 sample per pixel (raygrid --spp 1; POV-Ray -A), hard shadows (point lights, raygrid --light-radius 0), depth 5 (raygrid --max-depth 5; POV-Ray max_trace_level 5, its default), $threads threads (raygrid --threads $threads; POV-Ray +WT$threads); best of $repeat interleaved runs. Wall = whole process (parse, build, render, write); trace = raygrid's --stats render time, POV-Ray's own Trace Time. gears_size4 has no POV-Ray file and is left out."
} > "$tsv"

now() { date +%s.%N; }
best() { python3 -c "import sys; print(min(float(x) for x in sys.argv[1:]))" "$@"; }

for name in balls_size4 mount_size6 rings_size7 teapot_size6 tetra_size6 tree_size11; do
  nff=$spd/$name.nff; [ -f "$nff" ] || nff=$nff.xz
  pov=$out/$name.pov
  xz -dc "$spd/pov/$name.pov.xz" > "$pov"
  rw=() rt=() pw=() pt=()
  for ((k = 0; k < repeat; k++)); do
    t0=$(now)
    "$build/raygrid" render "$nff" --res "$res" --spp 1 --threads "$threads" --max-depth 5 --light-radius 0 \
      --stats -q -o "$out/$name.raygrid.png" 2> "$out/$name.raygrid.log"
    t1=$(now)
    rw+=("$(python3 -c "print($t1 - $t0)")")
    rt+=("$(sed -n 's/.*render \([0-9.]*\) s.*/\1/p' "$out/$name.raygrid.log" | head -1)")
    t0=$(now)
    povray +I"$pov" +O"$out/$name.pov.png" +FN +W"$res" +H"$res" -A +WT"$threads" -D -P -V +GA \
      2> "$out/$name.pov.log" > /dev/null
    t1=$(now)
    pw+=("$(python3 -c "print($t1 - $t0)")")
    pt+=("$(sed -n 's/.*Trace Time:.*(\([0-9.]*\) seconds).*/\1/p' "$out/$name.pov.log" | head -1)")
  done
  line="$name	$(best "${rw[@]}")	$(best "${rt[@]}")	$(best "${pw[@]}")	$(best "${pt[@]}")"
  echo "$line" | tee -a "$tsv"
done

python3 bench/spd_report.py povray "$tsv" docs/performance.md
