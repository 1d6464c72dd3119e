#!/usr/bin/env bash
# The host's own ceiling for rank scaling (docs/SCALING.md): one 1-rank, 1-thread intensity build
# alone, then one per core at once, independent processes sharing nothing but the machine; their
# slowdown is the cores' shared clock and memory, not svx's. Ceiling = cores × alone / median at
# once. Needs svx-build's Open MPI runtime (source device/mpi/env.sh on a lent host).
#
#   bench/host_ceiling.sh OUT_DIR [BIN_DIR]      writes OUT_DIR/alone.json, OUT_DIR/at-once-I.json
#                                                (svx-build's summaries) and prints the ceiling
set -euo pipefail
out=${1:?usage: bench/host_ceiling.sh OUT_DIR [BIN_DIR]}
bin=${2:-$(cd "$(dirname "$0")/.." && pwd)/build/app}
cores=$(nproc)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # svx-build is an MPI program
mkdir -p "$out"
src=synth:preset=intersecting:dims=384:kind=intensity:type=u8
"$bin/svx-build" -q "$src" --kind intensity --threads 1 -o /tmp/c-alone.svxdb \
  --summary-json "$out/alone.json"
for i in $(seq 0 $((cores - 1))); do
  "$bin/svx-build" -q "$src" --kind intensity --threads 1 -o "/tmp/c-$i.svxdb" \
    --summary-json "$out/at-once-$i.json" &
done
wait
rm -f /tmp/c-*.svxdb
python3 - "$out" "$cores" <<'PY'
import glob, json, statistics, sys
out, cores = sys.argv[1], int(sys.argv[2])
alone = json.load(open(f"{out}/alone.json"))["seconds"]
at_once = statistics.median(json.load(open(f))["seconds"] for f in glob.glob(f"{out}/at-once-*.json"))
print(f"host ceiling: alone {alone:.2f} s, {cores} at once median {at_once:.2f} s: "
      f"{cores * alone / at_once:.1f}x on {cores} cores")
PY
