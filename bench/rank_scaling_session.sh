#!/usr/bin/env bash
# One device call: rank scaling of the queue-balanced build on the lent 16-core host, the uniform
# volume at 1 and 16 ranks and the skewed one at every rank count (docs/SCALING.md). Pack the
# binaries here first (scripts/package-device.sh --mpi), then on the device:
#   bash bench/rank_scaling_session.sh          env: OUT (out/rank-scaling-session), UNIFORM_RANKS
#                                               ("1 16"), SKEWED_RANKS ("1 2 4 8 16")
# Each part writes its rows as it goes, so a call cut short keeps what it measured.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$ROOT/out/rank-scaling-session}
source "$ROOT/device/mpi/env.sh"
export BIN=$ROOT/device/app INPUT=synth LABEL_DIMS=${LABEL_DIMS:-1024} INTENSITY_DIMS=${INTENSITY_DIMS:-640}
nproc; uname -r
RANKS=${UNIFORM_RANKS:-1 16} SCENE=intersecting OUT=$OUT/uniform WORK=/tmp/svx-rs-uniform \
  bash "$ROOT/bench/rank_scaling.sh"
RANKS=${SKEWED_RANKS:-1 2 4 8 16} SCENE=skewed OUT=$OUT/skewed WORK=/tmp/svx-rs-skewed \
  bash "$ROOT/bench/rank_scaling.sh"
