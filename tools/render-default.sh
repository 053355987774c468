#!/usr/bin/env bash
# Set up, build, and render the bundled default scene to out/default.png.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
mkdir -p out
build/raygrid render scenes/default.ray -o out/default.png --stats
