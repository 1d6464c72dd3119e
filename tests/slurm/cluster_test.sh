#!/usr/bin/env bash
# slurm/*.sbatch on a real one-node Slurm cluster: Debian's munged, slurmctld and slurmd, started
# by this test as its own processes, configured in a temporary directory (own munge socket and
# key, own ports, state and spool directories, proctrack/linuxproc and task/none: no cgroups),
# all stopped at the end. Nothing of the system's services or configuration is touched. Through
# sbatch and the real srun (MpiDefault=none, as in Debian's default):
#   1. build.sbatch on 2 tasks: the database equals a single-process build's (content CRC), the
#      scripts having chosen srun --mpi=pmix; resume.sbatch after it has nothing to do;
#   2. build.sbatch cancelled (scancel) while its units are being committed, resume.sbatch
#      chained with --dependency=afterany as in slurm/README.md: the same content, and its log
#      says how many committed units it skipped;
#   3. build.sbatch with --no-merge (stopped before the merge), then merge.sbatch: the same content;
#   4. a missing input: the job fails at once with svx-build's one-line error;
#   5. MpiDefault=pmix (scontrol reconfigure): the scripts keep the site's default;
#   6. srun offering no MPI plugin Open MPI can use: the job stops before srun, naming SVX_SRUN_ARGS.
#
#   cluster_test.sh SOURCE_DIR BIN_DIR      (SVX_KEEP_SLURM_TEST=1 keeps the directory)
set -uo pipefail

SRC=${1:?usage: cluster_test.sh SOURCE_DIR BIN_DIR}
BIN=${2:?usage: cluster_test.sh SOURCE_DIR BIN_DIR}
export PATH="$PATH:/usr/sbin:/sbin"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # reach the tasks via sbatch

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
for prog in munged munge slurmctld slurmd sbatch srun scontrol squeue scancel sinfo ompi_info python3; do
  command -v "$prog" >/dev/null || fail "$prog is not installed (scripts/install-deps.sh installs it)"
done
[ "$(id -u)" -eq 0 ] || fail "needs root: the test cluster's SlurmUser and SlurmdUser are root"

# Short path: munge's and Slurm's sockets live in it.
T=$(mktemp -d /tmp/svx-slurm-XXXXXX) && chmod 755 "$T"  # munged: the socket path open to all
daemons=()  # "name pid", started in this order, stopped in the reverse one

stop_cluster() {
  if [ -n "${SLURM_CONF:-}" ] && [ ${#daemons[@]} -ge 2 ]; then
    scancel --quiet --full --user=root 2>/dev/null
    # Jobs gone from the queue and every slurmstepd gone (they leave sockets in the spool).
    for _ in $(seq 100); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && ! compgen -G "$T/spool/svxnode_*" >/dev/null && break
      sleep 0.2
    done
  fi
  local i name pid
  for ((i = ${#daemons[@]} - 1; i >= 0; i--)); do
    read -r name pid <<<"${daemons[i]}"
    kill -TERM "$pid" 2>/dev/null || continue
    for _ in $(seq 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.2
    done
    if kill -0 "$pid" 2>/dev/null; then
      echo "cluster_test: $name (pid $pid) did not stop on SIGTERM: SIGKILL" >&2
      kill -KILL "$pid" 2>/dev/null
    fi
    wait "$pid" 2>/dev/null
  done
  daemons=()
}
on_exit() {
  local rc=$?
  stop_cluster
  if [ "$rc" -ne 0 ]; then
    for f in "$T"/log/*.log "$T"/run/*.out; do
      [ -f "$f" ] && { echo "---- ${f#"$T"/} (last 30 lines)"; tail -n 30 "$f"; }
    done >&2
  fi
  if [ -n "${SVX_KEEP_SLURM_TEST:-}" ]; then echo "cluster_test: kept $T" >&2; else rm -rf "$T"; fi
}
trap on_exit EXIT
trap 'exit 1' INT TERM

# Waits (bounded) until "$@" succeeds.
wait_for() {  # SECONDS WHAT COMMAND...
  local seconds=$1 what=$2
  shift 2
  local end=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    [ "$SECONDS" -lt "$end" ] || fail "no $what after $seconds s"
    sleep 0.2
  done
}

# ---- the cluster ------------------------------------------------------------------------------
mkdir -p "$T"/{log,state,spool,run,tmp,data} && mkdir -m 700 "$T/munge-key" && mkdir -m 755 "$T/munge"
dd if=/dev/urandom of="$T/munge-key/munge.key" bs=1024 count=1 status=none && chmod 400 "$T/munge-key/munge.key"
socket=$T/munge/munge.socket
munged --foreground --socket="$socket" --key-file="$T/munge-key/munge.key" \
  --pid-file="$T/munge/munged.pid" --seed-file="$T/munge-key/munged.seed" \
  --log-file="$T/log/munged.log" >"$T/log/munged.log" 2>&1 &
daemons+=("munged $!")
wait_for 10 "munged socket" bash -c "munge -S '$socket' -n | unmunge -S '$socket'"

# Two free ports for slurmctld and slurmd (a concurrent run of this test picks others).
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))')
# The machine's real processors and memory, as slurmd sees them.
hw=$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]* //')
[[ $hw == *CPUs=* && $hw == *RealMemory=* ]] || fail "slurmd -C: $hw"
host=$(hostname -s)
cat >"$T/slurm.conf" <<EOF
ClusterName=svxtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
TmpFS=$T/tmp
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
FirstJobId=$(((RANDOM % 60000 + 1) * 1000))
KillWait=5
NodeName=svxnode NodeHostname=$host NodeAddr=127.0.0.1 $hw State=UNKNOWN
PartitionName=svx Nodes=svxnode Default=YES MaxTime=INFINITE State=UP
EOF
# Read only by cgroup plugins, of which this cluster has none (no cgroups in CI's VM).
echo "CgroupPlugin=autodetect" >"$T/cgroup.conf"
# Nothing of an enclosing Slurm job (ctest run inside one) may reach this cluster's jobs.
for v in $(compgen -v | grep -E '^(SLURM|SBATCH|SRUN|SALLOC)_'); do unset "$v"; done
# Open MPI names its shared-memory segments after the job (in /dev/shm by default): a concurrent
# run of this test, its own cluster giving the same job ids, must not meet them.
export SLURM_CONF=$T/slurm.conf TMPDIR=$T/tmp OMPI_MCA_btl_vader_backing_directory=$T/tmp

slurmctld -D -f "$SLURM_CONF" >"$T/log/slurmctld.out" 2>&1 &
daemons+=("slurmctld $!")
wait_for 20 "answer from slurmctld" bash -c 'scontrol ping | grep -q UP'
slurmd -D -N svxnode -f "$SLURM_CONF" >"$T/log/slurmd.out" 2>&1 &
daemons+=("slurmd $!")
wait_for 30 "idle node" bash -c '[ "$(sinfo -h -n svxnode -o %T)" = idle ]'
echo "cluster_test: [$SECONDS s] cluster up ($(sinfo -h -o '%P %D %T %c CPUs %m MB')), ports $ctld_port/$slurmd_port"

# ---- jobs -------------------------------------------------------------------------------------
cd "$T/run" || fail "cannot enter $T/run"
export SVX_BIN=$BIN
unset SVX_SRUN_ARGS SVX_BUILD_ARGS SVX_MEMORY_LIMIT SVX_WORKDIR SVX_OUTPUT
two_tasks=(--nodes=1 --ntasks-per-node=2 --cpus-per-task=1 --time=5)
one_task=(--nodes=1 --cpus-per-task=1 --time=5)

# Submits like a user would, echoing the command: submit [VAR=VALUE...] -- SBATCH_ARGS...
submit() {
  local vars=()
  while [ "$1" != -- ]; do
    vars+=("$1")
    shift
  done
  shift
  local shown="${vars[*]} sbatch --parsable $*"
  echo "\$ ${shown//"$SRC"/\$SRC}" >&2  # SRC: the source tree
  env "${vars[@]}" sbatch --parsable "$@"
}
state_of() { scontrol show job "$1" -o | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }
# Waits for job $1 to end (bounded), fails unless it ended in state $2.
wait_job() {  # JOB STATE SECONDS
  local end=$((SECONDS + $3)) s
  while :; do
    s=$(state_of "$1")
    case $s in PENDING | RUNNING | CONFIGURING | COMPLETING | SUSPENDED | '') ;; *) break ;; esac
    [ "$SECONDS" -lt "$end" ] || fail "job $1 still $s after $3 s"
    sleep 0.2
  done
  [ "$s" = "$2" ] || fail "job $1 ended $s, expected $2: $(cat "$T/run/"*"-$1.out" 2>/dev/null)"
  local f
  for f in "$T/run/"*"-$1.out"; do
    echo "job $1 $s, ${f##*/}:"
    sed 's/^/  | /' "$f"
  done
}
out_of() { cat "$T/run/"*"-$1.out"; }
expect_out() {  # JOB TEXT
  grep -qF -- "$2" "$T/run/"*"-$1.out" || fail "job $1's output lacks '$2': $(out_of "$1")"
}
crc() {
  "$BIN/svx" info "$1" --verify --json >"$T/info.json" 2>&1 || fail "svx info --verify $1: $(cat "$T/info.json")"
  grep -q '"problems": \[\]' "$T/info.json" || fail "$1 has bad records: $(cat "$T/info.json")"
  sed -n 's/.*"content_crc": *"\([0-9a-f]*\)".*/\1/p' "$T/info.json"
}
# Committed units in a work directory (its segments' intact records), 0 without one.
units_in() {
  local n
  n=$("$BIN/svx" info "$1" --json 2>/dev/null | sed -n 's/^  "committed_units": \([0-9]*\).*/\1/p')
  echo "${n:-0}"
}

# Volumes: a small one (18 units), and one with many small units to cancel a build amid them
# (320³: large enough that on an idle 2-core machine the build is still running when scancel lands).
"$BIN/svx" synth --preset nested-spheres --dims 40,36,96 --kind label -o "$T/data/small.nhdr" >/dev/null ||
  fail "svx synth small"
"$BIN/svx" synth --preset nested-spheres --dims 320 --kind label -o "$T/data/many.nhdr" >/dev/null ||
  fail "svx synth many"
job_toml() {  # NAME INPUT MEMORY_LIMIT
  printf 'input = "%s"\noutput = "out/%s.svxdb"\n[build]\nkind = "label"\nbrick_size = 8\nmemory_limit = "%s"\n' \
    "$2" "$1" "$3" >"$T/run/$1.toml"
}
job_toml small "$T/data/small.nhdr" 64M
job_toml many "$T/data/many.nhdr" 4M
job_toml missing "$T/data/nothing.nhdr" 64M
"$BIN/svx-build" --config small.toml --threads 2 -q -o "$T/ref-small.svxdb" || fail "reference build small"
"$BIN/svx-build" --config many.toml --threads 2 -q -o "$T/ref-many.svxdb" --summary-json "$T/ref-many.json" ||
  fail "reference build many"
ref_small=$(crc "$T/ref-small.svxdb")
ref_many=$(crc "$T/ref-many.svxdb")
total_many=$(sed -n 's/.*"units_built": *\([0-9]*\).*/\1/p' "$T/ref-many.json")
[ "${total_many:-0}" -gt 100 ] || fail "the many-unit volume has ${total_many:-?} units"

# 1. build.sbatch on 2 tasks, then resume.sbatch with nothing to resume.
jid=$(submit SVX_JOB=small.toml -- "${two_tasks[@]}" "$SRC/slurm/build.sbatch") || fail "sbatch build"
wait_job "$jid" COMPLETED 60
expect_out "$jid" "svx: srun's MPI plugin: pmix (Open MPI takes pmix; MpiDefault is none)"
expect_out "$jid" "on 2 ranks"
expect_out "$jid" "svx-build: wrote out/small.svxdb"
[ "$(crc out/small.svxdb)" = "$ref_small" ] || fail "build.sbatch's database differs from a single-process build"
rid=$(submit SVX_JOB=small.toml -- "${two_tasks[@]}" "$SRC/slurm/resume.sbatch") || fail "sbatch resume"
wait_job "$rid" COMPLETED 60
expect_out "$rid" "nothing to resume"
echo "cluster_test: [$SECONDS s] 1. build.sbatch on 2 tasks = single-process build ($ref_small); resume.sbatch: nothing to do"

# 2. The README's chain: build, and resume afterany; the build cancelled amid its units.
jid=$(submit SVX_JOB=many.toml -- "${two_tasks[@]}" "$SRC/slurm/build.sbatch") || fail "sbatch build"
rid=$(submit SVX_JOB=many.toml -- "${two_tasks[@]}" --dependency=afterany:"$jid" \
  "$SRC/slurm/resume.sbatch") || fail "sbatch resume"
# Polled by size (cheap: `svx info` reads every record, too slow a poll for this short build):
# a segment past 16 KiB holds a few units.
wait_for 60 "committed units of job $jid" bash -c '[ -n "$(find out/many.svxdb.work/segments -name "*.seg" -size +16k 2>/dev/null)" ]'
seen=$(units_in out/many.svxdb.work)
echo "\$ scancel $jid    # $seen units committed" >&2
scancel "$jid" || fail "scancel $jid"
wait_job "$jid" CANCELLED 30
left=$(units_in out/many.svxdb.work)
[ "$left" -lt "$total_many" ] || fail "the build had committed all $total_many units before scancel"
wait_job "$rid" COMPLETED 120
skipped=$(sed -n 's/.*resuming: \([0-9]*\) units already committed.*/\1/p' "$T/run/svx-resume-$rid.out")
[ -n "$skipped" ] || fail "resume.sbatch's log does not say what it skipped: $(out_of "$rid")"
if [ "$skipped" -lt "$seen" ] || [ "$skipped" -ge "$total_many" ]; then
  fail "resume skipped $skipped units; $seen were committed before scancel, $total_many in all"
fi
expect_out "$rid" "svx-build: wrote out/many.svxdb"
[ "$(crc out/many.svxdb)" = "$ref_many" ] || fail "the resumed database differs from an uninterrupted build"
echo "cluster_test: [$SECONDS s] 2. build cancelled after $seen+ of $total_many units ($left when it ended);" \
  "resume.sbatch skipped $skipped; same content ($ref_many)"

# 3. A build stopped before its merge, then merge.sbatch on one task.
rm -rf out
jid=$(submit SVX_JOB=small.toml SVX_BUILD_ARGS=--no-merge -- "${two_tasks[@]}" \
  "$SRC/slurm/build.sbatch") || fail "sbatch build --no-merge"
wait_job "$jid" COMPLETED 60
expect_out "$jid" "stopped before the merge"
[ ! -e out/small.svxdb ] || fail "a --no-merge build wrote the database"
mid=$(submit SVX_JOB=small.toml -- "${one_task[@]}" "$SRC/slurm/merge.sbatch") || fail "sbatch merge"
wait_job "$mid" COMPLETED 60
expect_out "$mid" "on 1 rank"
[ "$(crc out/small.svxdb)" = "$ref_small" ] || fail "merge.sbatch's database differs"
echo "cluster_test: [$SECONDS s] 3. build --no-merge, then merge.sbatch on 1 task: same content"

# 4. A missing input, SVX_SRUN_ARGS naming the plugin: svx-build's error, in a few lines.
start=$SECONDS
jid=$(submit SVX_JOB=missing.toml SVX_SRUN_ARGS=--mpi=pmix -- "${two_tasks[@]}" \
  "$SRC/slurm/build.sbatch") || fail "sbatch missing"
wait_job "$jid" FAILED 60
expect_out "$jid" "svx-build: error: $T/data/nothing.nhdr: cannot open for reading: No such file or directory"
! grep -q "srun's MPI plugin" "$T/run/svx-build-$jid.out" || fail "the scripts overrode SVX_SRUN_ARGS=--mpi=pmix"
! grep -qiE 'MPI_ABORT|PMI|-----' "$T/run/svx-build-$jid.out" || fail "MPI's text in the output: $(out_of "$jid")"
lines=$(wc -l <"$T/run/svx-build-$jid.out")
[ "$lines" -le 5 ] || fail "$lines lines of output for a missing input: $(out_of "$jid")"
echo "cluster_test: [$SECONDS s] 4. missing input: job failed in $((SECONDS - start)) s with $lines lines"

# 5. A site whose MpiDefault is pmix: the scripts keep it.
sed -i 's/^MpiDefault=none$/MpiDefault=pmix/' "$SLURM_CONF" && scontrol reconfigure || fail "reconfigure"
wait_for 20 "MpiDefault pmix" bash -c 'scontrol show config | grep -q "^MpiDefault *= *pmix"'
wait_for 30 "idle node" bash -c '[ "$(sinfo -h -n svxnode -o %T)" = idle ]'
rm -rf out
jid=$(submit SVX_JOB=small.toml -- "${two_tasks[@]}" "$SRC/slurm/build.sbatch") || fail "sbatch build"
wait_job "$jid" COMPLETED 60
expect_out "$jid" "svx: srun's MPI plugin: pmix (the site's MpiDefault)"
[ "$(crc out/small.svxdb)" = "$ref_small" ] || fail "the database differs with MpiDefault=pmix"
sed -i 's/^MpiDefault=pmix$/MpiDefault=none/' "$SLURM_CONF" && scontrol reconfigure || fail "reconfigure"
wait_for 20 "MpiDefault none" bash -c 'scontrol show config | grep -q "^MpiDefault *= *none"'
echo "cluster_test: [$SECONDS s] 5. MpiDefault=pmix: kept, same content"

# 6. srun without a plugin that Open MPI can use: the plugin directory of the clients (srun
# reads slurm.conf when it starts; slurmd gives the jobs SLURM_CONF) without mpi/pmix.
mkdir -p "$T/plugins"
plugin_dir=$(scontrol show config | sed -n 's/^PluginDir *= *//p')
for so in "$plugin_dir"/*.so; do
  case ${so##*/} in mpi_pmix*) ;; *) ln -s "$so" "$T/plugins/" ;; esac
done
sed -i "s|^ClusterName=.*|&\nPluginDir=$T/plugins|" "$SLURM_CONF"
srun --mpi=list 2>&1 | grep -qw pmix && fail "srun still offers pmix"
jid=$(submit SVX_JOB=small.toml -- "${two_tasks[@]}" "$SRC/slurm/build.sbatch") ||
  fail "sbatch without pmix"
wait_job "$jid" FAILED 60
expect_out "$jid" "SVX_SRUN_ARGS"
! grep -q "svx-build job" "$T/run/svx-build-$jid.out" || fail "the build ran without an MPI plugin"
echo "cluster_test: [$SECONDS s] 6. no usable plugin: stopped before srun, naming SVX_SRUN_ARGS"

echo "PASS: slurm scripts on a real Slurm cluster"
