#!/usr/bin/env bash
# Set up, build, and run every test through CTest. Tests that need ../shared/scenes report
# themselves as skipped when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
