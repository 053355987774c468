#!/usr/bin/env bash
# Installs what a fresh Debian 12 machine lacks to build and test raygrid, then configures and
# builds Release into build/. Safe to run again: apt is only called when something is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make pkg-config libfmt-dev libcli11-dev libstb-dev libtinyobjloader-dev libtbb-dev
          libopenexr-dev libassimp-dev libpng-dev libgtest-dev libsdl2-dev libembree-dev liblzma-dev xz-utils xvfb xauth xdotool python3 gnuplot-nox)
# Open MPI: 'raygrid render' under mpirun renders one image across ranks (docs/distributed.md).
packages+=(libopenmpi-dev openmpi-bin)
tools/apt-install.sh setup "${packages[@]}"

# CI (CI=true) builds with warnings as errors.
werror=OFF
[ "${CI:-}" = true ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DRAYGRID_WERROR="$werror" >/dev/null
cmake --build build -j"$(nproc)"
