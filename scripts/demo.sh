#!/usr/bin/env bash
# The main job on the built-in demo (scenes/demo.json: a generated hydrogen-orbital grid,
# no data files needed): render it with pre-integrated PT on the emulated GeForce3, render the
# exact Embree reference, and measure the emulated image against it, time next to error;
# the same for one real data set shipped in data/ (SPX, scenes/spx.json); then run the small
# experiment scenes/demo_experiment.json into out/demo/index.html.
set -euo pipefail
build=${1:-build/release}
here=$(cd "$(dirname "$0")/.." && pwd)
scene="$here/scenes/demo.json"
out=out/demo
mkdir -p "$out"
echo "== mesh"
"$build/tetrast" mesh info "$scene"
echo "== emulated GeForce3: pt/preint (RGBA8 table, RGBA8 framebuffer)"
"$build/tetrast" render "$scene" -o "$out/preint_gf3.png"
echo "== emulated GeForce3: pt/classic (Shirley-Tuchman, vertex colours)"
"$build/tetrast" render "$scene" --variant method=classic -o "$out/classic_gf3.png"
echo "== exact reference (Embree)"
"$build/tetrast" reference "$scene" -o "$out/reference.exr"
echo "== error of each against the reference"
"$build/tetrast" compare "$out/preint_gf3.png" "$out/reference.exr" --diff "$out/preint_diff.png"
"$build/tetrast" compare "$out/classic_gf3.png" "$out/reference.exr" --diff "$out/classic_diff.png"
echo "== real data set: SPX (data/spx/spx.vtk, 12,936 tets), emulated GeForce3 against the reference"
"$build/tetrast" render "$here/scenes/spx.json" -o "$out/spx_gf3.png"
"$build/tetrast" reference "$here/scenes/spx.json" -o "$out/spx_reference.exr"
"$build/tetrast" compare "$out/spx_gf3.png" "$out/spx_reference.exr" --diff "$out/spx_diff.png"
echo "== experiment: scenes/demo_experiment.json (variants x reference, HTML report)"
"$build/tetrast" report "$here/scenes/demo_experiment.json" -o "$out"
echo "images in $out/, report in $out/index.html"
