#!/usr/bin/env bash
# Fuzzes the scene and image readers under AddressSanitizer and UBSan (tools/fuzz_readers.py).
# Not part of the tests: a soak of some minutes. usage: tools/fuzz-readers.sh [CASES] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
tools/apt-install.sh fuzz cmake g++ make pkg-config libfmt-dev libcli11-dev libstb-dev libtinyobjloader-dev \
  libtbb-dev libopenexr-dev xz-utils python3
build=build-asan
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRAYGRID_VIEWER=OFF -DRAYGRID_TESTS=OFF -DRAYGRID_EMBREE=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer" >/dev/null
# The sanitizers make GCC warn inside libstdc++'s <regex>: the log is shown only on failure.
cmake --build "$build" -j"$(nproc)" --target raygrid_cli >"$build/build.log" 2>&1 || { cat "$build/build.log"; exit 1; }
exec python3 tools/fuzz_readers.py "$build/raygrid" "$build/fuzz" --cases "${1:-500}" --seed "${2:-1}"
