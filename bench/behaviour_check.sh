#!/usr/bin/env bash
# "No behaviour change" for a refactoring (issue 12): the same inputs built and rendered by two
# builds of svx — BEFORE (e.g. a worktree of an earlier commit, built with scripts/build.sh) and
# AFTER (default ./build) — and compared: each database's content CRC (`svx info --verify`, by
# AFTER's svx for both), each image byte for byte, and the build times side by side.
#
#   BEFORE=/tmp/before/build bash bench/behaviour_check.sh
#   env: AFTER (./build), OUT (out/behaviour-check), DIMS (160), RUNS (3: builds per case, the
#        median time), THREADS (2), AFTER_FLAGS_INTENSITY (flags AFTER needs to build what
#        BEFORE built by default, e.g. "--construction threshold --inner-resample dominant" when
#        BEFORE predates the error-fitted construction)
# Cases: the intersecting label preset (u8, u16), the CT-like intensity preset, the three real
# volumes of data/ (labels: frogtissue, torsoLabel; intensities: bonsai), one process; the label
# preset on 2 MPI ranks. Writes OUT/results.jsonl and prints a table; exits 1 when a CRC or an
# image differs.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
: "${BEFORE:?BEFORE=<build dir of the earlier commit>}"
AFTER=${AFTER:-$ROOT/build}
OUT=${OUT:-$ROOT/out/behaviour-check}
DIMS=${DIMS:-160}
RUNS=${RUNS:-3}
THREADS=${THREADS:-2}
AFTER_FLAGS_INTENSITY=${AFTER_FLAGS_INTENSITY:-}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
rm -rf "$OUT" && mkdir -p "$OUT/in"
SVX=$AFTER/app/svx
"$SVX" synth --preset intersecting --dims "$DIMS" --kind label -o "$OUT/in/labels-u8.nhdr" >/dev/null
"$SVX" synth --preset intersecting --dims "$DIMS" --kind label --type u16 -o "$OUT/in/labels-u16.nhdr" >/dev/null
"$SVX" synth --preset intersecting --dims "$DIMS" --kind intensity -o "$OUT/in/intensity-u8.nhdr" >/dev/null
cases=("labels-u8 label $OUT/in/labels-u8.nhdr 1" "labels-u16 label $OUT/in/labels-u16.nhdr 1"
  "intensity-u8 intensity $OUT/in/intensity-u8.nhdr 1" "frogtissue label $ROOT/data/frogtissue.mhd 1"
  "torso label $ROOT/data/torsoLabel.nii.gz 1" "bonsai intensity $ROOT/data/bonsai.nii.gz 1"
  "labels-u8-2ranks label $OUT/in/labels-u8.nhdr 2")
# One view for every case (both versions read it): the orbit about the volume centre, shading.
cat >"$OUT/in/view.toml" <<'TOML'
[image]
width = 256
height = 256
[camera.orbit]
azimuth = 30.0
elevation = 20.0
distance = 1.2
[render]
pixel_tolerance = 1.0
[effects]
shading = true
TOML
crc() { "$SVX" info "$1" --verify --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["verify"]["content_crc"])'; }
status=0
: >"$OUT/results.jsonl"
for c in "${cases[@]}"; do
  read -r name kind input ranks <<<"$c"
  declare -A crcs=() secs=()
  for side in before after; do
    bin=$BEFORE/app; [[ $side == after ]] && bin=$AFTER/app
    extra=(); [[ $side == after && $kind == intensity ]] && read -ra extra <<<"$AFTER_FLAGS_INTENSITY"
    db=$OUT/$name-$side.svxdb times=()
    for ((r = 0; r < RUNS; r++)); do
      launch=(); ((ranks > 1)) && launch=(mpirun -np "$ranks" --bind-to none)
      t0=$(date +%s.%N)
      "${launch[@]}" "$bin/svx-build" "$input" -o "$db" --kind "$kind" --threads "$THREADS" \
        --overwrite --restart -q "${extra[@]}"
      times+=("$(python3 -c "import time; print(f'{time.time() - $t0:.3f}')")")
    done
    secs[$side]=$(printf '%s\n' "${times[@]}" | sort -g | sed -n "$(((RUNS + 1) / 2))p")
    crcs[$side]=$(crc "$db")
    "$bin/svx-render" "$OUT/in/view.toml" -d "$db" --backend cpu -o "$OUT/$name-$side.png" >/dev/null
  done
  same_db=no; [[ ${crcs[before]} == "${crcs[after]}" ]] && same_db=yes
  same_img=no; cmp -s "$OUT/$name-before.png" "$OUT/$name-after.png" && same_img=yes
  [[ $same_db == yes && $same_img == yes ]] || status=1
  printf '{"case": "%s", "ranks": %s, "crc_before": "%s", "crc_after": "%s", "same_database": %s, "same_image": %s, "build_s_before": %s, "build_s_after": %s}\n' \
    "$name" "$ranks" "${crcs[before]}" "${crcs[after]}" "$([[ $same_db == yes ]] && echo true || echo false)" \
    "$([[ $same_img == yes ]] && echo true || echo false)" "${secs[before]}" "${secs[after]}" >>"$OUT/results.jsonl"
  printf '%-18s %s ranks  CRC %s %s  %-3s  image %-3s  build %6.2f s → %6.2f s\n' "$name" "$ranks" \
    "${crcs[before]}" "${crcs[after]}" "$same_db" "$same_img" "${secs[before]}" "${secs[after]}"
done
exit $status
