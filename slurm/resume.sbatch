#!/bin/bash
# Resumes an interrupted svx build (wall-time limit, node failure, SIGKILL of any rank). Resume
# is automatic: this runs exactly the command of slurm/build.sbatch, and svx-build skips every
# unit already committed in "<output>.work/", redoing at most the units that were in flight. The
# result is the same database as an uninterrupted build. It may run on a different node count.
# Chain it after the build so it only matters when the build did not finish:
#
#   jid=$(SVX_JOB=configs/build-cluster.toml sbatch --parsable slurm/build.sbatch)
#   SVX_JOB=configs/build-cluster.toml sbatch --dependency=afterany:$jid slurm/resume.sbatch
#
# If the output database already exists (a database under its final name is complete), there
# is nothing to resume and the job ends successfully. A changed configuration is refused with
# the keys that changed; add --restart to SVX_BUILD_ARGS to discard the old checkpoints.
#
# Environment: as slurm/build.sbatch (SVX_JOB, SVX_BIN, SVX_MEMORY_LIMIT, SVX_BUILD_ARGS,
# SVX_SRUN_ARGS, SVX_WORKDIR), plus SVX_OUTPUT when the job's output is not a plain
# 'output = "..."' line of the TOML (or is given in SVX_BUILD_ARGS).
#SBATCH --job-name=svx-resume
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --exclusive
#SBATCH --time=08:00:00
#SBATCH --output=svx-resume-%j.out
set -euo pipefail

: "${SVX_JOB:?set SVX_JOB to the build job TOML, e.g. SVX_JOB=configs/build-cluster.toml}"
cd "${SVX_WORKDIR:-${SLURM_SUBMIT_DIR:-$PWD}}"
SVX_BIN=${SVX_BIN:-$PWD/build/app}
threads=${SLURM_CPUS_PER_TASK:-1}
export SRUN_CPUS_PER_TASK=$threads

output=${SVX_OUTPUT:-$(sed -n 's/^output *= *"\(.*\)".*$/\1/p' "$SVX_JOB" | head -n 1)}
if [ -n "$output" ] && [ -e "$output" ]; then
  echo "svx-resume: $output exists: the build finished, nothing to resume"
  exit 0
fi

args=(--config "$SVX_JOB" --threads "$threads")
if [ -n "${SVX_MEMORY_LIMIT:-}" ]; then args+=(--memory-limit "$SVX_MEMORY_LIMIT"); fi
read -r -a extra <<<"${SVX_BUILD_ARGS:-}"
read -r -a srun_extra <<<"${SVX_SRUN_ARGS:-}"

echo "svx-resume job ${SLURM_JOB_ID:-?}: ${SLURM_NNODES:-?} nodes, ${SLURM_NTASKS:-?} ranks, $threads threads each, job $SVX_JOB"
srun --kill-on-bad-exit=1 "${srun_extra[@]}" "$SVX_BIN/svx-build" "${args[@]}" "${extra[@]}"
