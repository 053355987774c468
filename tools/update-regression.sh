#!/usr/bin/env bash
# Regenerates the stored regression image after an intended change to the picture.
# Look at the new render before committing it.
set -euo pipefail
cd "$(dirname "$0")/.."
build/raygrid render scenes/default.ray --res 64x48 --spp 4 --seed 1 -q -o tests/data/regression/default_64x48_spp4_seed1.pfm
echo "updated tests/data/regression/default_64x48_spp4_seed1.pfm"
