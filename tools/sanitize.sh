#!/usr/bin/env bash
# Builds raygrid and its tests with clang under AddressSanitizer and UBSan (build-san/, with the
# coverage hooks libFuzzer needs, so that tools/fuzz.sh reuses the same build) and runs the suite.
# usage: tools/sanitize.sh [ctest arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-san
tools/configure-san.sh
# The command and the test executables only: not the benchmarks (their smoke test is left out).
mapfile -t tests < <(find tests -name '*_test.cpp' -printf '%f\n' | sed 's/\.cpp$//' | sort)
cmake --build "$build" -j"$(nproc)" --target raygrid_cli "${tests[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0"
cd "$build"
# Open MPI's components are dlopen'ed and closed again at MPI_Finalize, leaking what they
# allocated; their frames are then unknown modules that no suppression can name. The tests that
# launch ranks run with every ASan and UBSan check but the leak check.
ranks='^RenderAcrossRanks\.'
ctest --output-on-failure -j"$(nproc)" --timeout 900 -E "^bench\.|$ranks" "$@"
ASAN_OPTIONS=${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0} ctest --output-on-failure -j"$(nproc)" --timeout 900 -R "$ranks" "$@"
