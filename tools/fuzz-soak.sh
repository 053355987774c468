#!/usr/bin/env bash
# The long fuzzing run, outside CI: 10^7 executions of every libFuzzer target (tools/fuzz.sh).
# Hours on two cores. usage: tools/fuzz-soak.sh [RUNS] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
exec tools/fuzz.sh "${1:-10000000}" "${2:-$RANDOM}"
