#!/usr/bin/env bash
# The distributed build as a user runs it: the real programs (svx synth, svx-build under
# mpirun, svx info --verify --json) on small generated volumes. One case per CTest test:
#
#   run_mpi_case.sh BIN_DIR CASE
#
#   identical_label, identical_intensity
#                   1, 2 and 3 ranks, N = 2/4, M = 1/2, --threads 1: one content CRC
#   kill_injected   SVX_TEST_KILL_AFTER_UNITS on every rank, on rank 1 only, and after the last
#                   unit (before assembly): the rerun resumes and gives the same content
#   kill_external   kill -9 of rank 1, then of rank 0 on the resumed run, at a varied instant
#   changed_config  a changed build after a crash is refused naming the key; --restart accepts
#                   it; the same build resumes on another rank count
#   summary_totals  the summary of a resumed 2-rank build counts every rank's units
#   assembly_threads  2 ranks bound to a core each, --threads 1: the assembly runs on both
#                   ranks' threads (the summary's assembly_threads), the database as 1 rank's
#   commit_notices  rank 1 slow: rank 0 waits for its units and reads its segment when told,
#                   not the whole work directory every few milliseconds
#   merge_only      --merge-only after the rank phase (or after --no-merge); a missing leaf
#                   unit is named (units are made missing by damaging their records)
#   bad_input       truncated raw file, wrong dims, unwritable output directory, missing input
#                   (reported once, without MPI_Abort)
#   full_disk       RLIMIT_FSIZE makes the database, then unit writes, fail: named file, no
#                   output, checkpoints kept; the rerun without the limit resumes
#
# Every failure names the check; the temporary directory is removed on exit (also on failure).
set -uo pipefail

BIN=${1:?usage: run_mpi_case.sh BIN_DIR CASE}
CASE=${2:?usage: run_mpi_case.sh BIN_DIR CASE}
SVX=$BIN/svx
BUILD=$BIN/svx-build
[ -x "$SVX" ] && [ -x "$BUILD" ] || { echo "FAIL: $SVX or $BUILD missing: build them first" >&2; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Every command is bounded: a hung mpirun fails the case instead of stalling the test run.
LIMIT_S=120

T=$(mktemp -d "${TMPDIR:-/tmp}/svx-mpi-$CASE-XXXXXX")
BG_PIDS=()
cleanup() {
  for p in "${BG_PIDS[@]}"; do kill -9 "$p" 2>/dev/null; done
  rm -rf "$T"
}
trap cleanup EXIT

fail() {
  echo "FAIL [$CASE]: $*" >&2
  exit 1
}
note() { echo "-- $*"; }

# run NAME CMD...: runs CMD with stdout+stderr in $T/NAME.log; RC holds the exit status.
run() {
  local name=$1
  shift
  timeout -k 5 "$LIMIT_S" "$@" >"$T/$name.log" 2>&1
  RC=$?
  [ "$RC" -ne 124 ] || fail "$name: timed out after ${LIMIT_S}s: $*"
}
log_of() { cat "$T/$1.log"; }
expect_ok() { [ "$RC" -eq 0 ] || fail "$1: exit $RC, expected 0:"$'\n'"$(log_of "$1")"; }
expect_failure() { [ "$RC" -ne 0 ] || fail "$1: exit 0, expected a failure:"$'\n'"$(log_of "$1")"; }
expect_log() {
  grep -qF -- "$2" "$T/$1.log" || fail "$1: output lacks '$2':"$'\n'"$(log_of "$1")"
}
expect_no_output() {
  [ ! -e "$1" ] || fail "$1 exists after a failed build"
  [ ! -e "$1.partial" ] || fail "$1.partial left behind by a failed build"
}
# Committed units in <output>.work (complete, intact records of its segments; a torn tail left
# by a killed writer does not count), as `svx info <dir> --json` reads them: also while a build
# appends; 0 without a work directory.
units_of() {
  local n
  n=$("$SVX" info "$1.work" --json 2>/dev/null | sed -n 's/^  "committed_units": \([0-9]*\).*/\1/p')
  echo "${n:-0}"
}
# units_at OUTPUT DEPTH: the committed units of one depth.
units_at() {
  "$SVX" info "$1.work" --json 2>/dev/null |
    python3 -c 'import json, sys; print(json.load(sys.stdin)["units_per_depth"].get(sys.argv[1], 0))' "$2"
}
# drop_units OUTPUT PATTERN: damages the record of every committed unit whose name matches the
# regular expression (its payload's first bytes overwritten), so that a resume builds it again;
# prints the names.
drop_units() {
  "$SVX" info "$1.work" --json | python3 -c '
import json, re, sys
work, pattern = sys.argv[1], sys.argv[2]
for u in json.load(sys.stdin)["units"]:
    if re.fullmatch(pattern, u["unit"]):
        with open(work + "/segments/" + u["segment"], "r+b") as f:
            f.seek(u["offset"] + 56)  # past the record header (docs/FORMAT.md section 11)
            f.write(b"XXXX")
        print(u["unit"])' "$1.work" "$2"
}

# mpirun with 2 or 3 ranks (more ranks than the 2 cores need --oversubscribe); arrays, not
# functions, so that `timeout` can run them.
MPI2=(mpirun -np 2)
MPI3=(mpirun -np 3 --oversubscribe)

# The content CRC of a database, after checking every record.
crc() {
  "$SVX" info "$1" --verify --json >"$T/info.json" 2>&1 || fail "svx info --verify $1 failed: $(cat "$T/info.json")"
  grep -q '"problems": \[\]' "$T/info.json" || fail "$1 has bad records: $(cat "$T/info.json")"
  local c
  c=$(sed -n 's/.*"content_crc": *"\([0-9a-f]*\)".*/\1/p' "$T/info.json")
  [ -n "$c" ] || fail "no verify.content_crc in svx info --json of $1"
  echo "$c"
}

# synth NAME KIND DIMS: an analytic scene (NRRD header + raw file) $T/NAME.nhdr.
synth() {
  run "synth-$1" "$SVX" synth --preset intersecting --dims "$3" --kind "$2" -o "$T/$1.nhdr"
  expect_ok "synth-$1"
}

# 72×60×96 at S = 8: node layers per depth 1, 2, 3, 6 for N = 2 (1, 2, 3 for N = 4).
DIMS=72,60,96

# ---------------------------------------------------------------------------------------------
# 72×60×128 at S = 8: node layers per depth 1, 2, 4, 8 for N = 2 (1, 2, 4 for N = 4); the ranks
# claim the units of every level from the shared queue (pipeline/unit_queue.h), so inner nodes
# read children other ranks built.
IDENTICAL_DIMS=72,60,128

identical() {
  local kind=$1
  shift
  synth v "$kind" "$IDENTICAL_DIMS"
  local flags=(--kind "$kind" --brick-size 8)
  local previous=""
  for nm in "$@"; do
    # N:M[:inner M]; the inner levels' M defaults to M here, so inner nodes read their
    # children's neighbours.
    local n m mi
    IFS=: read -r n m mi <<<"$nm"
    mi=${mi:-$m}
    local cfg=(${flags[@]} --block-width "$n" --overlap "$m" --inner-overlap "$mi")
    local id="$n-$m-$mi"
    run "one-$id" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/one-$id.svxdb"  # no mpirun at all
    expect_ok "one-$id"
    run "two-$id" "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/two-$id.svxdb"
    expect_ok "two-$id"
    expect_log "two-$id" "on 2 ranks, "
    local a b
    a=$(crc "$T/one-$id.svxdb") || exit 1
    b=$(crc "$T/two-$id.svxdb") || exit 1
    note "$kind N=$n M=$m inner M=$mi: 1 rank $a, 2 ranks $b"
    [ "$a" = "$b" ] || fail "$kind N=$n M=$m inner M=$mi: 2 ranks give content $b, 1 rank $a"
    [ "$a" != "$previous" ] || fail "$kind: N=$n M=$m inner M=$mi has the same content as the previous configuration"
    previous=$a
  done
  # 3 ranks (oversubscribed) and one worker thread per rank, on the first configuration.
  local n m mi
  IFS=: read -r n m mi <<<"$1"
  local cfg=(${flags[@]} --block-width "$n" --overlap "$m" --inner-overlap "${mi:-$m}")
  local ref
  ref=$(crc "$T/one-$n-$m-${mi:-$m}.svxdb") || exit 1
  run three "${MPI3[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/three.svxdb"
  expect_ok three
  expect_log three "on 3 ranks, "
  [ "$(crc "$T/three.svxdb")" = "$ref" ] || fail "3 ranks differ from 1 rank"
  run two-t1 "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" --threads 1 -o "$T/two-t1.svxdb"
  expect_ok two-t1
  [ "$(crc "$T/two-t1.svxdb")" = "$ref" ] || fail "2 ranks with --threads 1 differ from 1 rank"
  run one-t1 "$BUILD" "$T/v.nhdr" "${cfg[@]}" --threads 1 -o "$T/one-t1.svxdb"
  expect_ok one-t1
  [ "$(crc "$T/one-t1.svxdb")" = "$ref" ] || fail "1 rank with --threads 1 differs from the default"
}

case_identical_label() { identical label 2:2 2:1 2:2:0 4:2 4:1; }
case_identical_intensity() { identical intensity 2:2 4:1; }

# ---------------------------------------------------------------------------------------------
case_kill_injected() {
  synth v label "$DIMS"
  # Inner M = 2: the killed and resumed ranks exchange halos at their inner levels.
  local cfg=(--kind label --brick-size 8 --inner-overlap 2)
  run ref "$BUILD" "$T/v.nhdr" "${cfg[@]}" --keep-work -o "$T/ref.svxdb"
  expect_ok ref
  local ref total
  ref=$(crc "$T/ref.svxdb") || exit 1
  total=$(units_of "$T/ref.svxdb")
  note "reference $ref, $total units"

  # Every rank raises SIGKILL after its 3rd committed unit.
  run all-killed env SVX_TEST_KILL_AFTER_UNITS=3 mpirun -np 2 -x SVX_TEST_KILL_AFTER_UNITS \
    "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/a.svxdb"
  expect_failure all-killed
  expect_no_output "$T/a.svxdb"
  local found
  found=$(units_of "$T/a.svxdb")
  [ "$found" -ge 3 ] && [ "$found" -lt "$total" ] || fail "after the kill: $found committed units, expected 3..$((total - 1))"
  run a-resumed "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/a.svxdb"
  expect_ok a-resumed
  expect_log a-resumed "resuming: $found units already committed"
  [ "$(crc "$T/a.svxdb")" = "$ref" ] || fail "resumed build (all ranks killed) differs from an uninterrupted one"
  [ ! -e "$T/a.svxdb.work" ] || fail "the work directory outlived the committed database"

  # Only rank 1 is killed, after 2 units: a wrapper sets the variable for that rank alone.
  cat >"$T/kill-rank1.sh" <<'EOF'
#!/bin/sh
[ "${OMPI_COMM_WORLD_RANK:-}" = 1 ] && export SVX_TEST_KILL_AFTER_UNITS=2
exec "$@"
EOF
  chmod +x "$T/kill-rank1.sh"
  run rank1-killed "${MPI2[@]}" "$T/kill-rank1.sh" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/b.svxdb"
  expect_failure rank1-killed
  expect_log rank1-killed "signal 9"
  expect_no_output "$T/b.svxdb"
  found=$(units_of "$T/b.svxdb")
  [ "$found" -ge 2 ] || fail "after killing rank 1: $found committed units, expected at least 2"
  run b-resumed "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/b.svxdb"
  expect_ok b-resumed
  expect_log b-resumed "resuming: $found units already committed"
  [ "$(crc "$T/b.svxdb")" = "$ref" ] || fail "resumed build (rank 1 killed) differs from an uninterrupted one"

  # One process killed after its last unit: everything is committed but the database.
  run last-killed env SVX_TEST_KILL_AFTER_UNITS="$total" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/c.svxdb"
  expect_failure last-killed
  expect_no_output "$T/c.svxdb"
  [ "$(units_of "$T/c.svxdb")" -eq "$total" ] || fail "killed after the last unit: $(units_of "$T/c.svxdb") of $total units"
  run c-resumed "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/c.svxdb"
  expect_ok c-resumed
  expect_log c-resumed "resuming: $total units already committed"
  [ "$(crc "$T/c.svxdb")" = "$ref" ] || fail "build resumed before assembly differs"
}

# ---------------------------------------------------------------------------------------------
# Starts a 2-rank build in the background, waits until at least $2 units are committed, then
# kill -9 the process of rank $1. The build must not finish first.
kill_rank_after() {
  local rank=$1 target=$2 out=$3 name=$4
  shift 4
  rm -f "$T"/rank*.pid
  # 20 ms after each unit: the build outran the poll on a busy machine once the levels lost their
  # barriers (a kill after the database was written, or no kill at all).
  mpirun -np 2 -x SVX_PID_DIR="$T" -x SVX_TEST_UNIT_DELAY_MS=20 "$T/pid.sh" "$BUILD" "$@" -o "$out" \
    >"$T/$name.log" 2>&1 &
  local job=$!
  BG_PIDS+=("$job")
  local waited=0
  while [ "$(units_of "$out")" -lt "$target" ] || [ ! -s "$T/rank$rank.pid" ]; do
    kill -0 "$job" 2>/dev/null || fail "$name: the build ended before $target units were committed (too small to kill): $(log_of "$name")"
    sleep 0.02
    waited=$((waited + 1))
    [ "$waited" -lt 3000 ] || fail "$name: no $target units after 60 s"
  done
  kill -9 "$(cat "$T/rank$rank.pid")" || fail "$name: cannot kill rank $rank"
  wait "$job"
  RC=$?
  expect_failure "$name"
  [ ! -e "$out" ] || fail "$name: $out exists after a failed build"
  # A kill that lands in the assembly (every unit committed before the poll saw the target, on a
  # busy machine) leaves the database's temporary file <out>.partial, as any SIGKILL there must;
  # it never carries the final name, and the next run writes it anew (the caller checks that the
  # resumed build leaves none).
  local partial=""
  [ ! -e "$out.partial" ] || partial=", in the assembly ($out.partial left)"
  note "$name: rank $rank killed at $(units_of "$out") committed units (target $target)$partial"
}

case_kill_external() {
  # Large enough for a few seconds of work with one thread per rank.
  synth big intensity 192
  local cfg=(--kind intensity --brick-size 8 --inner-overlap 2 --threads 1)
  run ref "$BUILD" "$T/big.nhdr" --kind intensity --brick-size 8 --inner-overlap 2 -o "$T/ref.svxdb"
  expect_ok ref
  local ref
  ref=$(crc "$T/ref.svxdb") || exit 1
  # Each rank records its own process id (mpirun's pid is not the rank's).
  cat >"$T/pid.sh" <<'EOF'
#!/bin/sh
echo $$ > "$SVX_PID_DIR/rank$OMPI_COMM_WORLD_RANK.pid"
exec "$@"
EOF
  chmod +x "$T/pid.sh"
  # A varied instant: after 1..40 committed units of ~200 (printed, to reproduce a failure).
  local first=$((1 + RANDOM % 40))
  kill_rank_after 1 "$first" "$T/big.svxdb" first-kill "$T/big.nhdr" "${cfg[@]}"
  local after_first
  after_first=$(units_of "$T/big.svxdb")
  # Resume, and kill rank 0 this time, a little further on.
  kill_rank_after 0 $((after_first + 5 + RANDOM % 20)) "$T/big.svxdb" second-kill "$T/big.nhdr" "${cfg[@]}"
  expect_log second-kill "resuming: "
  local found
  found=$(units_of "$T/big.svxdb")
  [ "$found" -gt "$after_first" ] || fail "the second run committed nothing new"
  run resumed "${MPI2[@]}" "$BUILD" "$T/big.nhdr" "${cfg[@]}" -o "$T/big.svxdb"
  expect_ok resumed
  expect_log resumed "resuming: $found units already committed"
  [ ! -e "$T/big.svxdb.partial" ] || fail "the resumed build left big.svxdb.partial"
  [ "$(crc "$T/big.svxdb")" = "$ref" ] || fail "build resumed after two kill -9 differs from an uninterrupted one"
}

# ---------------------------------------------------------------------------------------------
case_changed_config() {
  synth v label "$DIMS"
  # A raw input, so that its modification time is in the fingerprint (see the report on
  # detached headers: tests/pipeline/build_fingerprint_test.cpp).
  local cfg=(--dims "$DIMS" --type u8 --kind label --brick-size 8)
  run ref1 "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 1 -o "$T/ref1.svxdb"
  expect_ok ref1
  run ref2 "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 2 -o "$T/ref2.svxdb"
  expect_ok ref2
  local ref1 ref2
  ref1=$(crc "$T/ref1.svxdb") || exit 1
  ref2=$(crc "$T/ref2.svxdb") || exit 1

  run crash env SVX_TEST_KILL_AFTER_UNITS=2 mpirun -np 2 -x SVX_TEST_KILL_AFTER_UNITS \
    "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 2 -o "$T/c.svxdb"
  expect_failure crash
  local found
  found=$(units_of "$T/c.svxdb")
  [ "$found" -ge 2 ] || fail "crash left $found units"

  run changed "${MPI2[@]}" "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 1 -o "$T/c.svxdb"
  expect_failure changed
  expect_log changed "holds the checkpoints of a different build"
  expect_log changed "overlap: was 2, now 1"
  expect_log changed "--restart"
  expect_no_output "$T/c.svxdb"
  [ "$(units_of "$T/c.svxdb")" -eq "$found" ] || fail "a refused build touched the checkpoints"

  # A modified input (its mtime) is a different build too.
  touch -r "$T/v.raw" "$T/stamp"
  touch -d '2001-02-03 04:05:06' "$T/v.raw"
  run touched "${MPI2[@]}" "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 2 -o "$T/c.svxdb"
  expect_failure touched
  expect_log touched "input_mtime: was"
  touch -r "$T/stamp" "$T/v.raw"

  # The same build resumes on another rank count and thread count (neither changes the content).
  run other-ranks "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 2 --threads 1 -o "$T/c.svxdb"
  expect_ok other-ranks
  expect_log other-ranks "resuming: $found units already committed"
  [ "$(crc "$T/c.svxdb")" = "$ref2" ] || fail "2-rank crash resumed on 1 rank differs"

  # --restart discards the old checkpoints and builds the new configuration.
  run crash2 env SVX_TEST_KILL_AFTER_UNITS=2 mpirun -np 2 -x SVX_TEST_KILL_AFTER_UNITS \
    "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 2 -o "$T/d.svxdb"
  expect_failure crash2
  run restarted "${MPI2[@]}" "$BUILD" "$T/v.raw" "${cfg[@]}" --overlap 1 --restart -o "$T/d.svxdb"
  expect_ok restarted
  grep -q "resuming" "$T/restarted.log" && fail "--restart resumed old checkpoints: $(log_of restarted)"
  [ "$(crc "$T/d.svxdb")" = "$ref1" ] || fail "--restart build differs from a fresh M=1 build"
  [ "$ref1" != "$ref2" ] || fail "M=1 and M=2 give the same content: the comparison proves nothing"
}

# ---------------------------------------------------------------------------------------------
# The job summary (--summary-json) of a resumed 2-rank build counts the units of every rank.
# Fails today: units_built / units_resumed are rank 0's own counters (app/build_main.cpp).
case_summary_totals() {
  synth v label "$DIMS"
  local cfg=(--kind label --brick-size 8)
  run crash env SVX_TEST_KILL_AFTER_UNITS=3 mpirun -np 2 -x SVX_TEST_KILL_AFTER_UNITS \
    "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/a.svxdb"
  expect_failure crash
  local found
  found=$(units_of "$T/a.svxdb")
  run resumed "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" --keep-work -o "$T/a.svxdb" --summary-json "$T/a.json"
  expect_ok resumed
  local total
  total=$(units_of "$T/a.svxdb")
  grep -q "\"units_resumed\": $found," "$T/a.json" ||
    fail "summary of a 2-rank resume: expected units_resumed $found: $(grep units_ "$T/a.json")"
  grep -q "\"units_built\": $((total - found))," "$T/a.json" ||
    fail "summary of a 2-rank resume: expected units_built $((total - found)): $(grep units_ "$T/a.json")"
}

# ---------------------------------------------------------------------------------------------
# Once the levels are done only rank 0 works: the assembly takes the threads of every rank on
# its node. Fails on the code before: the assembly ran on rank 0's --threads (1).
case_assembly_threads() {
  synth v intensity "$DIMS"
  local cfg=(--kind intensity --brick-size 8 --threads 1)
  run one "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/one.svxdb" --summary-json "$T/one.json"
  expect_ok one
  grep -q '"assembly_threads": 1,\?$' "$T/one.json" ||
    fail "1 rank, --threads 1: expected assembly_threads 1: $(grep assembly_threads "$T/one.json")"
  run two mpirun -np 2 --bind-to core "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/two.svxdb" --summary-json "$T/two.json"
  expect_ok two
  grep -q '"assembly_threads": 2,\?$' "$T/two.json" ||
    fail "2 ranks, --threads 1: expected assembly_threads 2: $(grep assembly_threads "$T/two.json")"
  [ "$(crc "$T/two.svxdb")" = "$(crc "$T/one.svxdb")" ] || fail "2 ranks' database differs from 1 rank's"
  cmp -s "$T/two.svxdb" "$T/one.svxdb" || fail "2 ranks' database bytes differ from 1 rank's"
}

# ---------------------------------------------------------------------------------------------
# A rank waiting for units of another rank learns of each commit from an MPI message and reads
# that rank's segment; the whole directory only after a second without one (polling read it
# every 0.2-5 ms).
#
# Rank 1 pauses 2 s after each unit it commits (SVX_TEST_UNIT_DELAY_MS). Its first claim is a
# pair of leaves (pipeline/level_builds.h claim_groups): the second is built only after the first
# unit's pause, and the unit above that reads both is one of the first rank 0 claims once it has
# built every other leaf, which takes it well under 2 s (about 1 s with the sanitizers, 2 cores
# shared with another test). So rank 0 waits for it by construction; with a 300 ms pause it
# sometimes reached that unit after the pause, never waited, and the case failed (CI, stop 29).
case_commit_notices() {
  synth v intensity "$DIMS"
  local cfg=(--kind intensity --brick-size 8 --threads 1)
  run one "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/one.svxdb"
  expect_ok one
  run two mpirun -np 1 "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/two.svxdb" --summary-json "$T/two.json" : \
    -np 1 env SVX_TEST_UNIT_DELAY_MS=2000 "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/two.svxdb" --summary-json "$T/two.json"
  expect_ok two
  python3 - "$T/two.json" <<'PY' || fail "rank 0's waits: $(grep -A3 'rank_wait\|refreshes' "$T/two.json")"
import json, sys
s = json.load(open(sys.argv[1]))
wait = s["phase_seconds"]["rank_wait"][0]
full, seg = s["rank_directory_refreshes"][0], s["rank_segment_refreshes"][0]
print(f"rank 0 waited {wait:.3f} s: {seg} segment reads on notice, {full} directory reads")
assert wait > 0.2, "rank 0 never waited: the case proves nothing"
assert seg >= 1 and full <= wait + 1
PY
  [ "$(crc "$T/two.svxdb")" = "$(crc "$T/one.svxdb")" ] || fail "2 ranks' content differs from 1 rank's"
}

# ---------------------------------------------------------------------------------------------
case_merge_only() {
  synth v intensity "$DIMS"
  local cfg=(--kind intensity --brick-size 8)
  run full "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" --keep-work -o "$T/m.svxdb"
  expect_ok full
  local ref
  ref=$(crc "$T/m.svxdb") || exit 1
  [ -d "$T/m.svxdb.work/segments" ] || fail "--keep-work removed the work directory"

  # As after an interrupted build: no database, no root level (depth 0), and one inner unit of
  # depth 2 missing (their records damaged): --merge-only rebuilds both from the committed leaves.
  rm -f "$T/m.svxdb"
  local merge inner
  merge=$(drop_units "$T/m.svxdb" 'd0-.*' | wc -l)
  [ "$merge" -gt 0 ] || fail "no unit of depth 0"
  inner=$(drop_units "$T/m.svxdb" 'd2-z0-y0-x0-.*' | wc -l)
  [ "$inner" -eq 1 ] || fail "expected one unit d2-z0-y0-x0-*, got $inner"
  run merge "$BUILD" "$T/v.nhdr" "${cfg[@]}" --merge-only --keep-work --summary-json "$T/merge.json" -o "$T/m.svxdb"
  expect_ok merge
  grep -q "\"units_built\": $((merge + 1))" "$T/merge.json" || fail "--merge-only built other than $((merge + 1)) units: $(cat "$T/merge.json")"
  [ "$(crc "$T/m.svxdb")" = "$ref" ] || fail "--merge-only database differs from the full build"

  # A missing leaf unit cannot be merged: named, nothing written.
  rm -f "$T/m.svxdb"
  local leaf
  leaf=$(drop_units "$T/m.svxdb" 'd3-z1-y1-x0-.*')
  [ -n "$leaf" ] || fail "no leaf unit d3-z1-y1-x0-*"
  run missing "$BUILD" "$T/v.nhdr" "${cfg[@]}" --merge-only -o "$T/m.svxdb"
  expect_failure missing
  expect_log missing "$leaf"
  expect_log missing "leaf unit missing"
  expect_no_output "$T/m.svxdb"

  # --no-merge: the ranks' units only, no merge level, no database; --merge-only finishes it.
  run nomerge "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" --no-merge -o "$T/n.svxdb"
  expect_ok nomerge
  expect_log nomerge "stopped before the merge (--no-merge)"
  [ ! -e "$T/n.svxdb" ] || fail "--no-merge wrote the database"
  [ "$(units_at "$T/n.svxdb" 3)" -gt 0 ] || fail "--no-merge left no leaf units"
  [ "$(units_at "$T/n.svxdb" 0)" -eq 0 ] || fail "--no-merge built the merge levels"
  run nomerge-merge "$BUILD" "$T/v.nhdr" "${cfg[@]}" --merge-only -o "$T/n.svxdb"
  expect_ok nomerge-merge
  [ "$(crc "$T/n.svxdb")" = "$ref" ] || fail "--no-merge then --merge-only differs from the full build"
}

# ---------------------------------------------------------------------------------------------
case_bad_input() {
  synth v label "$DIMS"
  local raw=(--dims "$DIMS" --type u8 --kind label --brick-size 8)
  cp "$T/v.raw" "$T/short.raw"
  truncate -s 300000 "$T/short.raw"
  run truncated "${MPI2[@]}" "$BUILD" "$T/short.raw" "${raw[@]}" -o "$T/t.svxdb"
  expect_failure truncated
  expect_log truncated "$T/short.raw: file has 300000 bytes, expected 414720"
  expect_no_output "$T/t.svxdb"
  [ ! -e "$T/t.svxdb.work" ] || fail "a build refused at the input created a work directory"

  run wrong-dims "${MPI2[@]}" "$BUILD" "$T/v.raw" --dims 72,60,95 --type u8 --kind label -o "$T/w.svxdb"
  expect_failure wrong-dims
  expect_log wrong-dims "$T/v.raw: file has 414720 bytes, expected 410400"
  expect_no_output "$T/w.svxdb"

  # Root ignores permission bits, so the unwritable place is a path through a regular file.
  echo "not a directory" >"$T/plain"
  run unwritable "${MPI2[@]}" "$BUILD" "$T/v.raw" "${raw[@]}" -o "$T/plain/out.svxdb"
  expect_failure unwritable
  expect_log unwritable "$T/plain"
  expect_log unwritable "Not a directory"
  [ "$(cat "$T/plain")" = "not a directory" ] || fail "the file in the way was modified"

  run missing-input "${MPI2[@]}" "$BUILD" "$T/nothing.raw" "${raw[@]}" -o "$T/n.svxdb"
  expect_failure missing-input
  expect_log missing-input "$T/nothing.raw"
  expect_no_output "$T/n.svxdb"
  # Every rank meets that error: they agree on it and exit, rank 0 printing it once; no MPI_Abort.
  [ "$(grep -c "nothing.raw" "$T/missing-input.log")" -eq 1 ] || fail "missing input reported not once: $(log_of missing-input)"
  ! grep -q MPI_ABORT "$T/missing-input.log" || fail "missing input ended in MPI_Abort: $(log_of missing-input)"

  # An existing database is not replaced without --overwrite.
  run first "$BUILD" "$T/v.raw" "${raw[@]}" -o "$T/e.svxdb"
  expect_ok first
  local before
  before=$(crc "$T/e.svxdb") || exit 1
  run again "${MPI2[@]}" "$BUILD" "$T/v.raw" "${raw[@]}" --overlap 1 -o "$T/e.svxdb"
  expect_failure again
  expect_log again "$T/e.svxdb: database already exists (--overwrite to replace it)"
  [ "$(crc "$T/e.svxdb")" = "$before" ] || fail "a refused build changed the existing database"
}

# ---------------------------------------------------------------------------------------------
case_full_disk() {
  synth v label "$DIMS"
  local cfg=(--kind label --brick-size 8)
  run ref "$BUILD" "$T/v.nhdr" "${cfg[@]}" --keep-work -o "$T/ref.svxdb"
  expect_ok ref
  local ref total db_kib
  ref=$(crc "$T/ref.svxdb") || exit 1
  total=$(units_of "$T/ref.svxdb")
  db_kib=$(($(stat -c %s "$T/ref.svxdb") / 1024))
  # A full disk as RLIMIT_FSIZE per rank (mpirun itself needs larger files for its shared
  # memory): writes past the limit fail with EFBIG, SIGXFSZ ignored so they return an error.
  cat >"$T/fsize.sh" <<'EOF'
#!/bin/bash
trap '' XFSZ
ulimit -f "$SVX_FSIZE_KIB"
exec "$@"
EOF
  chmod +x "$T/fsize.sh"

  # Units fit, the database does not: the failure names the partial database. The leaves are
  # committed first (--no-merge: a rank's segment of leaves may be as large as half the
  # database), the merge run under the limit appends only the inner units.
  run db-leaves "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" --no-merge -o "$T/a.svxdb"
  expect_ok db-leaves
  local limit=$((db_kib / 2))
  run db-full mpirun -np 2 -x SVX_FSIZE_KIB="$limit" "$T/fsize.sh" "$BUILD" "$T/v.nhdr" "${cfg[@]}" --merge-only -o "$T/a.svxdb"
  expect_failure db-full
  expect_log db-full "$T/a.svxdb.partial"
  expect_log db-full "File too large"
  expect_no_output "$T/a.svxdb"
  [ "$(units_of "$T/a.svxdb")" -eq "$total" ] || fail "database write failed but only $(units_of "$T/a.svxdb") of $total units are kept"
  run a-resumed "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/a.svxdb"
  expect_ok a-resumed
  expect_log a-resumed "resuming: $total units already committed"
  [ "$(crc "$T/a.svxdb")" = "$ref" ] || fail "resumed after a full disk (database) differs"

  # A segment may grow to a quarter of all the units' bytes: each rank commits some of its units
  # and fails on the next; the failure names the segment; the committed units are intact (the
  # resumed build reads every one of them back, checksums included) and the torn tail ignored.
  local small
  small=$(($(du -bc "$T/ref.svxdb.work/segments/"*.seg | tail -1 | cut -f1) / 4 / 1024 + 1))
  run unit-full mpirun -np 2 -x SVX_FSIZE_KIB="$small" "$T/fsize.sh" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/b.svxdb"
  expect_failure unit-full
  expect_log unit-full "$T/b.svxdb.work/segments/r"
  expect_log unit-full "File too large"
  expect_no_output "$T/b.svxdb"
  local kept
  kept=$(units_of "$T/b.svxdb")
  [ "$kept" -gt 0 ] && [ "$kept" -lt "$total" ] || fail "unit writes failed at ${small} KiB: $kept of $total units kept, expected some"
  note "file size limit ${small} KiB: $kept of $total units committed before the failure"
  run b-resumed "${MPI2[@]}" "$BUILD" "$T/v.nhdr" "${cfg[@]}" -o "$T/b.svxdb"
  expect_ok b-resumed
  expect_log b-resumed "resuming: $kept units already committed"
  [ "$(crc "$T/b.svxdb")" = "$ref" ] || fail "resumed after a full disk (units) differs"
}

declare -F "case_$CASE" >/dev/null || fail "unknown case '$CASE'"
"case_$CASE"
echo "PASS [$CASE]"
