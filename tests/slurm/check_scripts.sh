#!/usr/bin/env bash
# Checks the sbatch scripts of slurm/ without a Slurm cluster:
#   * bash -n (and shellcheck -S warning where installed);
#   * every #SBATCH line is "#SBATCH --option[=value]" with a known sbatch option, and they all
#     come before the first command (sbatch stops reading directives there);
#   * every svx-build flag they pass exists in `svx-build --help`; every program they call
#     through $SVX_BIN exists in the build tree;
#   * runs build.sbatch, resume.sbatch and merge.sbatch for real, `srun` being a shim that
#     runs `mpirun -np 2`, on a tiny generated volume, and checks the databases.
#
#   check_scripts.sh SOURCE_DIR BIN_DIR
set -uo pipefail

SRC=${1:?usage: check_scripts.sh SOURCE_DIR BIN_DIR}
BIN=${2:?usage: check_scripts.sh SOURCE_DIR BIN_DIR}
SCRIPTS=(build resume merge)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

T=$(mktemp -d "${TMPDIR:-/tmp}/svx-slurm-XXXXXX")
trap 'rm -rf "$T"' EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# sbatch options the scripts may use (long forms).
KNOWN="job-name nodes ntasks ntasks-per-node ntasks-per-socket cpus-per-task exclusive time
output error partition account mem mem-per-cpu signal requeue open-mode constraint qos mail-type
mail-user chdir"

"$BIN/svx-build" --help >"$T/help.txt" 2>&1 || fail "$BIN/svx-build --help failed"
for s in "${SCRIPTS[@]}"; do
  f=$SRC/slurm/$s.sbatch
  [ -f "$f" ] || fail "$f missing"
  bash -n "$f" || fail "$f: syntax error"
  if command -v shellcheck >/dev/null; then shellcheck -S warning "$f" || fail "$f: shellcheck warnings"; fi
  grep -q '^set -euo pipefail$' "$f" || fail "$f: no 'set -euo pipefail'"
  [ "$(head -n 1 "$f")" = "#!/bin/bash" ] || fail "$f: first line is not #!/bin/bash"

  # Directives: well-formed, known, before the first command.
  seen_command=0
  n=0
  while IFS= read -r line; do
    n=$((n + 1))
    case $line in
      '#SBATCH'*)
        [ "$seen_command" -eq 0 ] || fail "$f:$n: #SBATCH after the first command is ignored by sbatch"
        [[ $line =~ ^#SBATCH\ --([a-z-]+)(=[^[:space:]]+)?$ ]] || fail "$f:$n: malformed directive: $line"
        opt=${BASH_REMATCH[1]}
        [[ " $(echo $KNOWN) " == *" $opt "* ]] || fail "$f:$n: unknown sbatch option --$opt"
        ;;
      '#'* | '') ;;
      *) seen_command=1 ;;
    esac
  done <"$f"
  grep -q '^#SBATCH --job-name=' "$f" || fail "$f: no --job-name"
  grep -q '^#SBATCH --time=' "$f" || fail "$f: no --time"

  # svx-build flags: those in the args arrays, and any after svx-build on the srun line.
  flags=$(grep -E '^\s*args(\+)?=\(' "$f" | grep -oE -- '--[a-z][a-z0-9-]*' | sort -u)
  [ -n "$flags" ] || fail "$f: passes no svx-build flags?"
  for flag in $flags; do
    grep -qE -- "(^|[ ,])$flag( |,|$)" "$T/help.txt" || fail "$f: svx-build has no flag $flag"
  done
  srun_line=$(grep -E '^\s*srun ' "$f") || fail "$f: no srun line"
  after=${srun_line#*svx-build\"}
  for flag in $(echo "$after" | grep -oE -- '--[a-z][a-z0-9-]*'); do
    grep -qE -- "(^|[ ,])$flag( |,|$)" "$T/help.txt" || fail "$f: svx-build has no flag $flag"
  done
  grep -q -- '--threads "\$threads"' "$f" || fail "$f: threads not passed on"
  grep -q 'threads=\${SLURM_CPUS_PER_TASK' "$f" || fail "$f: threads not from SLURM_CPUS_PER_TASK"
  # Programs called through $SVX_BIN must exist in the build tree.
  for prog in $(grep -oE '\$SVX_BIN/[A-Za-z0-9_-]+' "$f" | sed 's|\$SVX_BIN/||' | sort -u); do
    [ -x "$BIN/$prog" ] || fail "$f calls $prog, which is not in $BIN"
  done
done
grep -q -- '--merge-only' "$SRC/slurm/merge.sbatch" || fail "merge.sbatch does not pass --merge-only"
grep -q '^#SBATCH --ntasks=1$' "$SRC/slurm/merge.sbatch" || fail "merge.sbatch is not one task"

# ---- run them, with srun → mpirun -np 2 ------------------------------------------------------
mkdir -p "$T/shim"
cat >"$T/shim/srun" <<'SHIM'
#!/bin/bash
# srun stand-in: drops srun's own options, runs the program on 2 ranks (1 for --ntasks=1).
np=2
while [ $# -gt 0 ] && [[ $1 == -* ]]; do
  [[ $1 == --ntasks=1 || $1 == -n1 ]] && np=1
  shift
done
echo "srun shim: mpirun -np $np $*" >&2
exec mpirun -np "$np" "$@"
SHIM
chmod +x "$T/shim/srun"
export PATH="$T/shim:$PATH"

cd "$T" || fail "cannot enter $T"
"$BIN/svx" synth --preset nested-spheres --dims 40,36,96 --kind label -o "$T/v.nhdr" >"$T/synth.log" 2>&1 ||
  fail "svx synth: $(cat "$T/synth.log")"
cat >"$T/job.toml" <<'TOML'
input = "v.nhdr"
output = "out/v.svxdb"
[build]
kind = "label"
brick_size = 8
memory_limit = "64M"
TOML
crc() {
  "$BIN/svx" info "$1" --verify --json >"$T/info.json" 2>&1 || fail "svx info --verify $1: $(cat "$T/info.json")"
  grep -q '"problems": \[\]' "$T/info.json" || fail "$1 has bad records"
  sed -n 's/.*"content_crc": *"\([0-9a-f]*\)".*/\1/p' "$T/info.json"
}
"$BIN/svx-build" v.nhdr --kind label --brick-size 8 -q -o "$T/ref.svxdb" || fail "reference build failed"
ref=$(crc "$T/ref.svxdb")

# Slurm's environment as a 1-CPU task would see it.
export SVX_JOB=job.toml SVX_BIN=$BIN SLURM_SUBMIT_DIR=$T SLURM_CPUS_PER_TASK=1 SLURM_JOB_ID=1 SLURM_NNODES=2 SLURM_NTASKS=2
sbatch_run() {  # NAME SCRIPT
  timeout -k 5 120 bash "$SRC/slurm/$2.sbatch" >"$T/$1.log" 2>&1
}
sbatch_run build build || fail "build.sbatch failed: $(cat "$T/build.log")"
grep -q 'srun shim: mpirun -np 2' "$T/build.log" || fail "build.sbatch did not go through srun"
grep -q 'on 2 ranks' "$T/build.log" || fail "build.sbatch did not run 2 ranks: $(cat "$T/build.log")"
[ "$(crc out/v.svxdb)" = "$ref" ] || fail "build.sbatch database differs from a direct build"
sbatch_run done resume || fail "resume.sbatch after a finished build failed: $(cat "$T/done.log")"
grep -q 'nothing to resume' "$T/done.log" || fail "resume.sbatch rebuilt a finished database: $(cat "$T/done.log")"

# Interrupted build (every rank killed after 2 units), then resume.sbatch.
rm -rf out
SVX_TEST_KILL_AFTER_UNITS=2 sbatch_run killed build && fail "the killed build succeeded"
[ ! -e out/v.svxdb ] || fail "a killed build left out/v.svxdb"
sbatch_run resumed resume || fail "resume.sbatch failed: $(cat "$T/resumed.log")"
grep -q 'resuming: ' "$T/resumed.log" || fail "resume.sbatch did not resume: $(cat "$T/resumed.log")"
[ "$(crc out/v.svxdb)" = "$ref" ] || fail "resumed database differs"

# Rank phase kept, merge levels and database gone; merge.sbatch (one task) finishes it.
rm -rf out
SVX_BUILD_ARGS=--keep-work sbatch_run kept build || fail "build.sbatch --keep-work failed: $(cat "$T/kept.log")"
rm -rf out/v.svxdb out/v.svxdb.work/units/d0
sbatch_run merge merge || fail "merge.sbatch failed: $(cat "$T/merge.log")"
grep -q 'srun shim: mpirun -np 1' "$T/merge.log" || fail "merge.sbatch did not run one task"
[ "$(crc out/v.svxdb)" = "$ref" ] || fail "merge.sbatch database differs"
echo "PASS: slurm scripts"
