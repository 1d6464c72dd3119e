#!/usr/bin/env bash
# The writer paths under injected faults (fault_shim.c): for each fault, a single-process
# svx-build must fail cleanly (non-zero exit, one "svx-build: error:" line naming the file and
# the system's reason), leave no database that verifies, and the rerun without the fault must
# resume to the content CRC of an undisturbed build. A short write must not fail at all.
#   run_fault_cases.sh BIN_DIR SHIM
set -uo pipefail
BIN=${1:?usage: run_fault_cases.sh BIN_DIR SHIM}
SHIM=${2:?usage: run_fault_cases.sh BIN_DIR SHIM}
T=$(mktemp -d "${TMPDIR:-/tmp}/svx-fault-XXXXXX")
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
crc() {
  "$BIN/svx" info "$1" --verify --json 2>/dev/null |
    sed -n 's/.*"content_crc": *"\([0-9a-f]*\)".*/\1/p'
}
"$BIN/svx" synth --preset intersecting --dims 48 --kind label -o "$T/v.nhdr" >/dev/null ||
  fail "svx synth"
cfg=(--kind label --brick-size 8 --threads 2 -q)
"$BIN/svx-build" "$T/v.nhdr" "${cfg[@]}" -o "$T/ref.svxdb" || fail "reference build"
ref=$(crc "$T/ref.svxdb")
[ -n "$ref" ] || fail "no reference CRC"

# op errno after target: the target is what the fault hits (.work/: unit files, .partial: the
# database being assembled and its rename into place).
cases=(
  "write ENOSPC 0 out.svxdb.work/"
  "write EIO 3 out.svxdb.work/"
  "fsync EIO 2 out.svxdb.work/"
  "rename EIO 1 out.svxdb.work/"
  "write ENOSPC 0 out.svxdb.partial"
  "write EIO 0 out.svxdb.partial"
  "fsync EIO 0 out.svxdb.partial"
  "rename EIO 0 out.svxdb.partial"
  "rename EIO 1 out.svxdb.partial"
)
n=0
for c in "${cases[@]}"; do
  read -r op errno after target <<<"$c"
  out="$T/out.svxdb"
  rm -rf "$out" "$out.work" "$out.partial"
  log="$T/log.$n"
  SVX_FAULT_OP=$op SVX_FAULT_ERRNO=$errno SVX_FAULT_AFTER=$after SVX_FAULT_PATH=$T/${target} \
    LD_PRELOAD=$SHIM timeout 120 "$BIN/svx-build" "$T/v.nhdr" "${cfg[@]}" -o "$out" >"$log" 2>&1
  rc=$?
  [ "$rc" -ne 0 ] || fail "[$c] the build succeeded despite the fault"
  [ "$rc" -ne 124 ] || fail "[$c] the build hung"
  grep -q "^svx-build: error: " "$log" || fail "[$c] no error line: $(cat "$log")"
  [ "$(grep -c . "$log")" -eq 1 ] || fail "[$c] more than one line: $(cat "$log")"
  want=$([ "$errno" = ENOSPC ] && echo "No space left on device" || echo "Input/output error")
  grep -q "$want" "$log" || fail "[$c] the reason is not named: $(cat "$log")"
  if [ -e "$out" ] && [ -n "$(crc "$out")" ]; then fail "[$c] a database that verifies was left"; fi
  "$BIN/svx-build" "$T/v.nhdr" "${cfg[@]}" -o "$out" >"$log.rerun" 2>&1 ||
    fail "[$c] the rerun failed: $(cat "$log.rerun")"
  [ "$(crc "$out")" = "$ref" ] || fail "[$c] the rerun's content differs from the reference"
  echo "ok [$c]: $(cat "$log")"
  n=$((n + 1))
done

# Short writes (every write returns half of what was asked): correct code loops, same content.
rm -rf "$T/out.svxdb" "$T/out.svxdb.work"
SVX_FAULT_OP=short SVX_FAULT_PATH=$T/out.svxdb LD_PRELOAD=$SHIM \
  timeout 120 "$BIN/svx-build" "$T/v.nhdr" "${cfg[@]}" -o "$T/out.svxdb" >"$T/log.short" 2>&1 ||
  fail "[short writes] the build failed: $(cat "$T/log.short")"
[ "$(crc "$T/out.svxdb")" = "$ref" ] || fail "[short writes] content differs from the reference"
echo "ok [short writes]: same content"
echo "all $((n + 1)) fault cases passed"
