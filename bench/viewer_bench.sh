#!/usr/bin/env bash
# Viewer benchmark: for a scene (default scenes/default.ray) at 128x128 (scale 4) and 512x512
# (scale 1), both in a 512x512 window under Xvfb, reports the time from launch to the first
# complete frame, and the refreshes per second while idle (render done) and while flying
# (W/S pressed every 50 ms through xdotool, each press restarting the render).
# Usage: bench/viewer_bench.sh [BUILD_DIR] [SCENE]; REFRESH_MS="100 1" THREADS=0 SECONDS_EACH=3.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
scene=${2:-scenes/default.ray}
bin="$build/raygrid"
refreshList=${REFRESH_MS:-"100 1"}
threads=${THREADS:-0}
phase=${SECONDS_EACH:-3}

for tool in xvfb-run xdotool; do
  command -v "$tool" >/dev/null || { echo "viewer_bench: $tool is not installed (tools/setup.sh)" >&2; exit 1; }
done
[ -x "$bin" ] || { echo "viewer_bench: $bin not found; build the raygrid target first" >&2; exit 1; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "threads: ${threads} (0 = every core), scene: $scene, spp 16, Xvfb 24-bit"
echo "refresh_ms  film      first_complete_ms(launch)  (window)  idle_refresh/s  flying_refresh/s  restarts"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# One measurement; runs inside xvfb-run. Prints one result line.
cat > "$work/one.sh" <<'INNER'
set -u
bin=$1; scene=$2; res=$3; scale=$4; refresh=$5; threads=$6; phase=$7; out=$8
echo "# bench: input comes from xdotool; a script turns the status lines on" > "$out.script"
t0=$(date +%s%N)
"$bin" view "$scene" --res "$res" --scale "$scale" --refresh-ms "$refresh" --threads "$threads" \
  --script "$out.script" > "$out" 2> "$out.err" &
pid=$!
wid=$(timeout 60 xdotool search --sync --onlyvisible --name 'raygrid view' | head -1)
# Wait for the first complete frame (status line with finished=1), at most 10 minutes.
for _ in $(seq 1 12000); do
  grep -q 'finished=1' "$out" 2>/dev/null && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.05
done
t1=$(date +%s%N)
echo "launch_to_complete_ms=$(( (t1 - t0) / 1000000 ))" > "$out.launch"
sleep "$phase"
echo "fly_start" >> "$out.launch"
presses=$(( phase * 20 / 2 ))
for _ in $(seq 1 $presses); do
  xdotool key --window "$wid" w; sleep 0.05
  xdotool key --window "$wid" s; sleep 0.05
done
xdotool key --window "$wid" Escape 2>/dev/null || true
wait $pid
INNER

for refresh in $refreshList; do
  for cfg in "128x128 4" "512x512 1"; do
    set -- $cfg
    res=$1; scale=$2
    out="$work/run-$refresh-$res.txt"
    timeout 900 xvfb-run -a -s "-screen 0 1024x768x24" bash "$work/one.sh" "$bin" "$scene" "$res" "$scale" \
      "$refresh" "$threads" "$phase" "$out" || { echo "viewer_bench: run failed"; cat "$out.err"; exit 1; }
    launch=$(sed -n 's/launch_to_complete_ms=//p' "$out.launch")
    # Idle: refreshes after the first complete frame while the view stays 1; flying: views > 1.
    awk -v refresh="$refresh" -v res="$res" -v launch="$launch" '
      /^status/ {
        for (i = 2; i <= NF; ++i) { split($i, kv, "="); v[kv[1]] = kv[2] }
        t = v["t_ms"] + 0; view = v["view"] + 0
        if (view == 1 && v["finished"] == 1) { if (!idleN++) idle0 = t; idle1 = t }
        if (view > 1) { if (!flyN++) fly0 = t; fly1 = t; views = view }
      }
      /^summary/ { for (i = 2; i <= NF; ++i) { split($i, kv, "="); s[kv[1]] = kv[2] } }
      END {
        idleRate = idle1 > idle0 ? (idleN - 1) * 1000 / (idle1 - idle0) : 0
        flyRate = fly1 > fly0 ? (flyN - 1) * 1000 / (fly1 - fly0) : 0
        printf "%-11s %-9s %-26s %-9s %-15.1f %-17.1f %d\n", refresh, res, launch, s["first_complete_ms"], idleRate, flyRate, views - 1
      }' "$out"
  done
done
