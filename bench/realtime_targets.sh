#!/usr/bin/env bash
# The real-time targets of docs/performance.md ("Real time"), measured side by side:
#   1. the default scene, 512x512, 1 spp: one full-resolution frame on 2 threads and on 1, and
#      on 2 threads with one light picked per hit (--light-sampling one);
#   2. the first coarse picture after a restart (the viewer's previews), 512x512, 2 threads, and
#      the first full-resolution pass behind the coarse ones;
#   3. image hashes for 1, 2 and all threads, packets on and off (equal hashes, equal bytes);
#   4. primary rays only (--aov depth, 1 spp, 1024x1024, 1 thread) on SPD teapot 6, tetra 6 and
#      balls 4: `raygrid bench`'s traversal time for the same rays, the render phase, the process;
#   5. the viewer under Xvfb during a drag: black pixels in any dumped frame, first pictures.
# Usage: bench/realtime_targets.sh [BUILD_DIR]; REPEATS=5 (best kept), SPD=../shared/scenes/spd.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
repeats=${REPEATS:-5}
spd=${SPD:-../shared/scenes/spd}
bench="$build/bench/realtime_bench"
raygrid="$build/raygrid"
for f in "$bench" "$raygrid"; do
  [ -x "$f" ] || { echo "realtime_targets: $f not found; build raygrid_cli and realtime_bench first" >&2; exit 1; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), load $(cut -d' ' -f1-3 /proc/loadavg)"
best() { grep "^$2:" "$1" | sed 's/.*: \([0-9.]*\) ms.*/\1/'; }

echo "== 1. default scene, 512x512, 1 spp, one frame (best of $repeats)"
for t in 2 1; do
  "$bench" --res 512 --spp 1 --threads "$t" --repeats "$repeats" > "$work/frame$t.txt"
  echo "threads $t: $(best "$work/frame$t.txt" 'best frame') ms, $(grep '^rays' "$work/frame$t.txt")"
done
awk -v a="$(best "$work/frame1.txt" 'best frame')" -v b="$(best "$work/frame2.txt" 'best frame')" \
  'BEGIN { printf "2 threads over 1: %.2fx\n", a / b }'
"$bench" --res 512 --spp 1 --threads 2 --repeats "$repeats" --light-sampling one > "$work/frame-one.txt"
echo "threads 2, --light-sampling one: $(best "$work/frame-one.txt" 'best frame') ms, $(grep '^rays' "$work/frame-one.txt")"

echo "== 2. first coarse picture after a restart, 512x512, 2 threads"
"$bench" --res 512 --threads 2 --repeats 20 --previews | tail -2

echo "== 3. image hashes (default scene, 512x512, 1 spp)"
for t in 1 2 0; do
  for p in off on; do
    echo "threads $t packets $p: $("$bench" --res 512 --threads "$t" --packets "$p" --repeats 1 | grep hash)"
  done
done
echo "packets, 2 threads: off $(best <("$bench" --res 512 --threads 2 --packets off --repeats "$repeats") 'best frame') ms," \
  "on $(best <("$bench" --res 512 --threads 2 --packets on --repeats "$repeats") 'best frame') ms"

echo "== 4. primary rays only: --aov depth, 1 spp, 1024x1024, 1 thread (best of 3)"
echo "bench: raygrid bench's primary set (thread CPU time); render: realtime_bench's frame (thread CPU"
echo "time, best of 3); process: raygrid render ... -o x.png, user+sys CPU time and wall (bench/process_time.py, best of 3)"
echo "bench16: the same rays as 4x4 packets (World::intersect16), what the renderer's --packets auto traces"
echo "scene          bench_ms  bench16_ms  render_ms  process_cpu_ms  process_wall_ms  render/bench  render/bench16  process_cpu/bench"
for scene in teapot_size6 tetra_size6 balls_size4; do
  file="$spd/$scene.nff"
  # The bench's primary set is one ray per pixel centre of the same camera: its time is rays/rate.
  "$raygrid" bench "$file" --res 1024 --threads 1 --peer none --repeat 3 > "$work/bench.txt"
  bench_ms=$(awk '$1 == "primary" { printf "%.1f", $2 / $4 / 1000 }' "$work/bench.txt")
  bench16_ms=$(awk '$1 == "primary16" { printf "%.1f", $2 / $4 / 1000 }' "$work/bench.txt")
  render_ms=$("$bench" "$file" --aov depth --res 1024 --threads 1 --repeats 3 | sed -n 's/best frame thread cpu: \([0-9.]*\) ms/\1/p')
  cpu_best=1e9 wall_best=1e9
  for _ in 1 2 3; do
    python3 bench/process_time.py \
      "$raygrid" render "$file" --aov depth --res 1024 --spp 1 --threads 1 -q -o "$work/depth.png" > "$work/time.txt"
    read -r user sys wall < "$work/time.txt"
    cpu_best=$(awk -v a="$cpu_best" -v u="$user" -v s="$sys" 'BEGIN { c = (u + s) * 1000; print c < a ? c : a }')
    wall_best=$(awk -v a="$wall_best" -v w="$wall" 'BEGIN { print w * 1000 < a ? w * 1000 : a }')
  done
  awk -v s="$scene" -v b="$bench_ms" -v b16="$bench16_ms" -v r="$render_ms" -v c="$cpu_best" -v w="$wall_best" \
    'BEGIN { printf "%-14s %8.1f %11.1f %10.1f %15.0f %16.0f %13.2f %15.2f %18.2f\n", s, b, b16, r, c, w, r / b, r / b16, c / b }'
done

echo "== 5. the viewer under Xvfb: a 1.5 s drag at 512x512, 2 threads, every frame dumped"
if command -v xvfb-run > /dev/null; then
  printf '300 drag left 100 200 400 200 1500\n2600 quit\n' > "$work/drag.txt"
  timeout 120 xvfb-run -a -s "-screen 0 800x600x24" "$raygrid" view scenes/default.ray --res 512x512 --scale 1 \
    --threads 2 --script "$work/drag.txt" --dump-frames "$work/frames" > "$work/view.txt" 2>&1 || true
  python3 bench/frame_stats.py "$work/frames" | tail -1
  echo "views shown during the drag (300-1800 ms): $(awk -F'\t' 'NR > 1 && $3 >= 300 && $3 <= 1800 { print $5 }' \
    "$work/frames/index.tsv" | sort -un | wc -l) distinct, in $(awk -F'\t' 'NR > 1 && $3 >= 300 && $3 <= 1800' \
    "$work/frames/index.tsv" | wc -l) refreshes"
  grep -o 'view=[0-9]* .*first_picture_ms=[0-9][0-9.]*' "$work/view.txt" | sed 's/view=\([0-9]*\) .*first_picture_ms=/\1 /' |
    sort -u | cut -d' ' -f2 | cut -d= -f2 | sort -n |
    awk '{ v[NR] = $1 } END { if (NR) printf "first pictures of the views (status lines): min %.1f ms, median %.1f ms, max %.1f ms\n", v[1], v[int((NR + 1) / 2)], v[NR] }'
else
  echo "xvfb-run is not installed (tools/setup.sh)"
fi
