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

# srun's MPI plugin: the one SVX_SRUN_ARGS names; else the site's MpiDefault when the Open MPI
# of svx-build can use it; else pmix when srun offers it and Open MPI was built with PMIx (as
# Debian's is); else stop here rather than let every rank fail in MPI_Init.
mpi_args=()
if [[ " ${SVX_SRUN_ARGS:-} " != *" --mpi"* ]]; then
  offered=$(srun --mpi=list 2>&1 | sed -n 's/^[[:space:]]\{1,\}\([a-z0-9_]\{1,\}\)$/\1/p' | tr '\n' ' ')
  offered=${offered% }
  default=$(scontrol show config 2>/dev/null | sed -n 's/^MpiDefault *= *//p')
  usable=""  # what Open MPI can take from srun: PMIx (its pmix ext* components), PMI-2 (s2)
  ompi="no ompi_info here to tell what the MPI takes"
  if command -v ompi_info >/dev/null; then
    components=$(ompi_info --parsable 2>/dev/null | cut -d: -f1-4 | sort -u)
    # Open MPI ≥ 5 has PMIx built in (no pmix framework); 4.x through an ext* component.
    grep -qE '^mca:pmix:ext|^ompi:version:full:([5-9]|[1-9][0-9])' <<<"$components" && usable+="pmix "
    grep -q '^mca:pmix:s2:' <<<"$components" && usable+="pmi2 "
    usable=${usable% }
    ompi="Open MPI takes ${usable:-neither pmix nor pmi2}"
  fi
  if [ "${default:-none}" != none ] && [[ " $offered " == *" ${default%%_v*} "* ]] &&
    { [ -z "$usable" ] || [[ " $usable " == *" ${default%%_v*} "* ]]; }; then
    echo "svx: srun's MPI plugin: $default (the site's MpiDefault)"
  else
    for plugin in pmix pmi2; do
      if [[ " $usable " == *" $plugin "* && " $offered " == *" $plugin "* ]]; then
        mpi_args=("--mpi=$plugin")
        break
      fi
    done
    if [ ${#mpi_args[@]} -eq 0 ]; then
      echo "svx: error: no srun MPI plugin that svx-build's MPI can use: srun offers ${offered:-none}," \
        "MpiDefault is ${default:-unknown}, $ompi." \
        "Set SVX_SRUN_ARGS to your site's srun flag, e.g. SVX_SRUN_ARGS=--mpi=pmix" >&2
      exit 2
    fi
    echo "svx: srun's MPI plugin: ${mpi_args[0]#--mpi=} ($ompi; MpiDefault is ${default:-none})"
  fi
fi

echo "svx-resume job ${SLURM_JOB_ID:-?}: ${SLURM_NNODES:-?} nodes, ${SLURM_NTASKS:-?} ranks, $threads threads each, job $SVX_JOB"
srun --kill-on-bad-exit=1 "${mpi_args[@]}" "${srun_extra[@]}" "$SVX_BIN/svx-build" "${args[@]}" "${extra[@]}"
