#!/usr/bin/env bash
# The GPU table of docs/PERFORMANCE.md ("Real GPU"), in one run: a 512³ u16 volume at
# 1920 × 1080 through each technique, a shaded frame with shadows and ambient occlusion, the
# light-volume rebuild, a path-traced frame (with and without the area light), the pre-integrated table and the histograms, each as `voltf` prints
# it with `--time` (the median of several frames for a render).
#
#   bash docs/bench/gpu.sh            # on a machine with a GPU (the hardware adapter)
#   bash docs/bench/gpu.sh --quick    # 128³ at 480 × 270 on lavapipe: tries the script itself
#
# Set VOLTF to use another binary (default target/release/voltf, built when missing). The
# figures go to stdout, one line per measurement, after the adapter's name; the images and
# files to a temporary folder, removed at the end. Nothing here is a test: the tests never
# need a GPU.
set -euo pipefail
cd "$(dirname "$0")/../.."

voltf=${VOLTF:-target/release/voltf}
if [ ! -x "$voltf" ]; then
    cargo build --release -p voltf
fi

size=512 pixels=1920x1080 frames=20 adapter=hardware
if [ "${1:-}" = --quick ]; then
    size=128 pixels=480x270 frames=3 adapter=cpu
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
volume="$work/phantom-$size.nrrd"
preset=tests/data/presets/slicer-volume-property.vp.json

echo "# voltf GPU figures: phantom ${size}³ u16, ${pixels}, ${frames} frames per render, $(date -u +%F)"
"$voltf" convert "sample:phantom?size=$size" --out "$volume" >/dev/null
"$voltf" info "$volume" | tr -d '\n' | cut -c1-200
echo

render() {
    # One line: the technique's median frame time and the adapter's name, plus the lighting
    # and empty-space lines when there are any.
    "$voltf" render "$volume" --preset "$preset" --size "$pixels" --frames "$frames" \
        --adapter "$adapter" --time --out "$work/frame.png" "$@"
}

echo "## techniques (step 0.5 voxel, unshaded)"
for technique in pre post preintegrated tf2d iso mip minip average; do
    render --technique "$technique" --shading off
done

echo "## shaded, shadows and ambient occlusion (pre-integrated); the light rebuild"
render --technique preintegrated --shading on --shadows on --ao on

echo "## path traced (64 paths per pixel, studio; then with the area light)"
"$voltf" render "$volume" --preset "$preset" --size "$pixels" --adapter "$adapter" --time \
    --technique pathtraced --samples 64 --out "$work/traced.png"
"$voltf" render "$volume" --preset "$preset" --size "$pixels" --adapter "$adapter" --time \
    --technique pathtraced --samples 64 --area-light on --out "$work/traced-light.png"

echo "## the pre-integrated table (256², exact and fast)"
for mode in exact fast; do
    "$voltf" preintegrate --preset "$preset" --step 0.5 --mode "$mode" --time \
        --out "$work/table-$mode.png"
done

echo "## histograms (load, 1D, 2D, boundary)"
"$voltf" histogram "$volume" --time --out "$work/histogram.json"
