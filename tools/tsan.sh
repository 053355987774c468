#!/usr/bin/env bash
# Builds the threaded tests under ThreadSanitizer with the World and grid built serially
# (RAYGRID_TBB=OFF: TSan cannot see inside the uninstrumented oneTBB) and runs them: the renderer's
# workers, flushes and pauses, determinism across thread counts, the world build. usage: tools/tsan.sh
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-tsan
tests=(renderer_test packet_render_test regression_image_test world_build_test)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRAYGRID_TSAN=ON -DRAYGRID_TBB=OFF -DRAYGRID_EMBREE=OFF \
  >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${tests[@]}"
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
cd "$build"
# Only the executables built here: ctest knows every test of the tree.
for t in "${tests[@]}"; do "tests/$t" --gtest_brief=1; done
