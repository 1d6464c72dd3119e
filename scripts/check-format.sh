#!/usr/bin/env bash
# The formatting check CI runs (ctest -L style): every C, C++ and CUDA file git tracks must be
# exactly what clang-format makes of it under .clang-format. The version is pinned to Debian 12's
# clang-format-14, since another version formats some constructs differently.
#   scripts/check-format.sh          list the files that differ, exit 1 if any
#   scripts/check-format.sh --fix    format them in place
set -euo pipefail
cd "$(dirname "$0")/.."
tool=${CLANG_FORMAT:-clang-format-14}
command -v "$tool" >/dev/null || {
  echo "check-format: $tool not found (Debian package clang-format-14: scripts/install-deps.sh)" >&2
  exit 2
}
version=$("$tool" --version)
[[ $version == *" 14."* ]] || { echo "check-format: need clang-format 14, found: $version" >&2; exit 2; }
mapfile -t files < <(git ls-files -- '*.h' '*.hpp' '*.c' '*.cpp' '*.cu' '*.cuh')
if [ "${1:-}" = "--fix" ]; then
  "$tool" -i --style=file -- "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  "$tool" --style=file --dry-run --Werror -- "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -ne 0 ]; then
  printf 'check-format: %d of %d files differ from .clang-format (scripts/check-format.sh --fix):\n' \
    "${#bad[@]}" "${#files[@]}" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files formatted"
