#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for RUNS executions each (CI: 20000; the soak:
# tools/fuzz-soak.sh) from its seed corpus, in process, under ASan and UBSan, built in build-san/
# (tools/configure-san.sh, shared with tools/sanitize.sh). A crash leaves its input in
# build-san/fuzz/crash-*, to become a regression test. usage: tools/fuzz.sh [RUNS] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-20000}
seed=${2:-1}
build=build-san
targets=(ray_reader nff_reader obj_reader pnm_decoder pfm_decoder exr_decoder stb_image_decoder)
[ -f "$build/CMakeCache.txt" ] || tools/configure-san.sh
cmake --build "$build" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
mkdir -p "$build/fuzz"
for t in "${targets[@]}"; do
  # A scratch copy of the seeds: libFuzzer adds what it finds to its first corpus folder.
  work="$build/fuzz/$t"
  rm -rf "$work"
  mkdir -p "$work"
  cp tests/fuzz/corpus/"${t%_reader}"/* "$work"/ 2>/dev/null || cp tests/fuzz/corpus/"${t%_decoder}"/* "$work"/
  start=$(date +%s)
  # rss_limit_mb: a reader that allocates as a header says fails here; timeout: nor may it hang.
  "$build/tests/fuzz/fuzz_$t" "$work" -runs="$runs" -seed="$seed" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$build/fuzz/crash-$t-" -print_final_stats=1 >"$build/fuzz/$t.log" 2>&1 ||
    { tail -n 60 "$build/fuzz/$t.log"; echo "fuzz: $t failed (log: $build/fuzz/$t.log)" >&2; exit 1; }
  echo "fuzz: $t: $runs runs in $(($(date +%s) - start)) s, $(grep -o 'cov: [0-9]*' "$build/fuzz/$t.log" | tail -1)"
done
