#!/usr/bin/env bash
# Checks the sbatch scripts of slurm/ without a Slurm cluster:
#   * bash -n (and shellcheck -S warning where installed);
#   * every #SBATCH line is "#SBATCH --option[=value]" with a known sbatch option, and they all
#     come before the first command (sbatch stops reading directives there);
#   * every svx-build flag they pass exists in `svx-build --help`; every program they call
#     through $SVX_BIN exists in the build tree;
#   * the choice of srun's MPI plugin is the same block in all three, and srun gets it.
# tests/slurm/cluster_test.sh runs them for real, on a Slurm cluster it starts.
#
#   check_scripts.sh SOURCE_DIR BIN_DIR
set -uo pipefail

SRC=${1:?usage: check_scripts.sh SOURCE_DIR BIN_DIR}
BIN=${2:?usage: check_scripts.sh SOURCE_DIR BIN_DIR}
SCRIPTS=(build resume merge)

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

# The MPI plugin choice: the same block in every script, before its srun, which passes it on.
block() { sed -n '/^# srun.s MPI plugin:/,/^fi$/p' "$1"; }
first=$(block "$SRC/slurm/build.sbatch")
[ -n "$first" ] || fail "build.sbatch has no MPI plugin block"
for s in "${SCRIPTS[@]}"; do
  f=$SRC/slurm/$s.sbatch
  [ "$(block "$f")" = "$first" ] || fail "$f: its MPI plugin block differs from build.sbatch's"
  grep -qE '^srun .*"\$\{mpi_args\[@\]\}" "\$\{srun_extra\[@\]\}"' "$f" || fail "$f: srun does not get \${mpi_args[@]}"
  grep -q 'SVX_SRUN_ARGS=--mpi=pmix' <<<"$first" || fail "the MPI plugin refusal does not name SVX_SRUN_ARGS"
done
echo "PASS: slurm scripts (static checks; tests/slurm/cluster_test.sh runs them on Slurm)"
