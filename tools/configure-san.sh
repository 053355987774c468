#!/usr/bin/env bash
# Configures build-san/: clang with AddressSanitizer, UBSan and libFuzzer's coverage hooks, the
# one build that tools/sanitize.sh (the suite) and tools/fuzz.sh (the fuzz targets) share.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/apt-install.sh sanitize clang libclang-rt-dev
flags="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g1"
cmake -S . -B build-san -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$flags" \
  -DRAYGRID_EMBREE=OFF -DRAYGRID_FUZZ=ON >/dev/null
