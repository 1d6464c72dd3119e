#!/bin/bash
# Distributed build of one svx job (ARCHITECTURE §3): one MPI rank per node, each building its z-slab
# with all the cores of its task, rank 0 then merging into one database.
#
#   SVX_JOB=configs/build-cluster.toml sbatch --nodes=8 slurm/build.sbatch
#
# Environment (all optional but SVX_JOB):
#   SVX_JOB           the build job TOML (input, output, [build], [input]; configs/*.toml)
#   SVX_BIN           folder holding svx-build (default: build/app under the submit directory)
#   SVX_MEMORY_LIMIT  per-rank budget for work-unit buffers, e.g. 48G (overrides the TOML's)
#   SVX_BUILD_ARGS    further svx-build flags, e.g. "--keep-work --summary-json out/s.json"
#   SVX_SRUN_ARGS     further srun flags for this site, e.g. "--mpi=pmix"
#   SVX_WORKDIR       where relative paths of the job resolve (default: the submit directory)
# Worker threads per rank = the task's CPUs ($SLURM_CPUS_PER_TASK).
#
# Checkpoints go to "<output>.work/" beside the output, which must be on a file system shared
# by all nodes. If the job ends early (wall time, node failure), submit slurm/resume.sbatch
# (or this script again): the build resumes from the committed units.
#SBATCH --job-name=svx-build
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=32
#SBATCH --exclusive
#SBATCH --time=08:00:00
#SBATCH --output=svx-build-%j.out
set -euo pipefail

: "${SVX_JOB:?set SVX_JOB to the build job TOML, e.g. SVX_JOB=configs/build-cluster.toml}"
cd "${SVX_WORKDIR:-${SLURM_SUBMIT_DIR:-$PWD}}"
SVX_BIN=${SVX_BIN:-$PWD/build/app}
threads=${SLURM_CPUS_PER_TASK:-1}
# Slurm ≥ 22.05: srun no longer inherits --cpus-per-task from sbatch.
export SRUN_CPUS_PER_TASK=$threads

args=(--config "$SVX_JOB" --threads "$threads")
if [ -n "${SVX_MEMORY_LIMIT:-}" ]; then args+=(--memory-limit "$SVX_MEMORY_LIMIT"); fi
read -r -a extra <<<"${SVX_BUILD_ARGS:-}"
read -r -a srun_extra <<<"${SVX_SRUN_ARGS:-}"

echo "svx-build job ${SLURM_JOB_ID:-?}: ${SLURM_NNODES:-?} nodes, ${SLURM_NTASKS:-?} ranks, $threads threads each, job $SVX_JOB"
# --kill-on-bad-exit: one failed rank ends the step at once (its committed units stay).
srun --kill-on-bad-exit=1 "${srun_extra[@]}" "$SVX_BIN/svx-build" "${args[@]}" "${extra[@]}"
