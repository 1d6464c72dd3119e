#!/bin/bash
# The merge alone, as one task: the levels above the slabs and the database, from the units
# the ranks committed in "<output>.work/" (run the build with --keep-work in SVX_BUILD_ARGS, or
# after a build job whose rank phase finished but whose merge did not). Inner units a partial
# run left out are built here; a missing leaf unit is an error naming it (resume the build).
#
#   SVX_JOB=configs/build-cluster.toml sbatch slurm/merge.sbatch
#
# Environment: SVX_JOB, SVX_BIN, SVX_MEMORY_LIMIT, SVX_BUILD_ARGS, SVX_SRUN_ARGS, SVX_WORKDIR
# as in slurm/build.sbatch. Threads = $SLURM_CPUS_PER_TASK.
#SBATCH --job-name=svx-merge
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=32
#SBATCH --time=04:00:00
#SBATCH --output=svx-merge-%j.out
set -euo pipefail

: "${SVX_JOB:?set SVX_JOB to the build job TOML, e.g. SVX_JOB=configs/build-cluster.toml}"
cd "${SVX_WORKDIR:-${SLURM_SUBMIT_DIR:-$PWD}}"
SVX_BIN=${SVX_BIN:-$PWD/build/app}
threads=${SLURM_CPUS_PER_TASK:-1}
export SRUN_CPUS_PER_TASK=$threads

args=(--merge-only --config "$SVX_JOB" --threads "$threads")
if [ -n "${SVX_MEMORY_LIMIT:-}" ]; then args+=(--memory-limit "$SVX_MEMORY_LIMIT"); fi
read -r -a extra <<<"${SVX_BUILD_ARGS:-}"
read -r -a srun_extra <<<"${SVX_SRUN_ARGS:-}"

echo "svx-merge job ${SLURM_JOB_ID:-?}: one task, $threads threads, job $SVX_JOB"
srun --ntasks=1 "${srun_extra[@]}" "$SVX_BIN/svx-build" "${args[@]}" "${extra[@]}"
