#!/usr/bin/env bash
# Checks that every C++ file in the repository is formatted by its .clang-format (clang-format 14,
# Debian 12's); prints the files that differ and exits 1 if any does. `--fix` formats them instead.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/apt-install.sh check-format clang-format
mapfile -t files < <(git ls-files '*.cpp' '*.h')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  printf 'not formatted by .clang-format (tools/check-format.sh --fix):\n' >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files formatted"
