#!/usr/bin/env bash
# voltf against VTK's CPU ray caster on the MR and CT heads of tests/data, interleaved (the
# machine's speed drifts: compare within a round). Each round: voltf with packed texels,
# voltf without, VTK — MR, then CT; 512², post-classification, step ½ voxel, unshaded.
#
#   bash docs/bench/vtk_compare.sh [ROUNDS]        # pip install vtk numpy; voltf built in release
#
# VOLTF names the binary (default: $CARGO_TARGET_DIR or target/, release/voltf).
set -euo pipefail
cd "$(dirname "$0")/../.."
voltf="${VOLTF:-${CARGO_TARGET_DIR:-target}/release/voltf}"
out=$(mktemp -d)
"$voltf" convert tests/data/mri-head-128x128x84.nrrd --out "$out/mr.nrrd" >/dev/null
"$voltf" convert tests/data/ct-head-headsq.nrrd --out "$out/ct.nrrd" >/dev/null
views=("mr tests/data/mri-head-128x128x84.nrrd docs/bench/mri-three-peaks.json"
       "ct tests/data/ct-head-headsq.nrrd docs/images/ct-three-peaks.json")
for round in $(seq 1 "${1:-3}"); do
  for view in "${views[@]}"; do
    read -r name file preset <<<"$view"
    for packed in on off; do
      line=$("$voltf" render "$file" --preset "$preset" --technique post --step 0.5 \
        --size 512x512 --frames 9 --time --shading off --packed-texels "$packed" \
        --out "$out/voltf-$name.png" 2>&1 | grep '^render:')
      echo "round $round $name voltf packed texels $packed: $line"
    done
    line=$(python3 docs/bench/vtk_render.py "$out/$name.nrrd" "$preset" --step 0.5 --frames 9 \
      --out "$out/vtk-$name.png" 2>/dev/null)
    echo "round $round $name $line"
  done
done
echo "images in $out"
