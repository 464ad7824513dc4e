#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job on the bundled default scene: statistics,
# layout, atlas, bake (AO + normals), glTF export and a headless Vulkan render of the AO.
# Outputs land in out/demo/ (override: scripts/demo.sh [MESH] [OUTDIR]).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mesh=${1:-$root/scenes/spot_control_mesh.obj}
out=${2:-$root/out/demo}
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh" release
mkdir -p "$out"
cli="$root/build/release/cli/rectatlas"
"$cli" stats "$mesh" | tee "$out/stats.txt"
"$cli" stats --json "$mesh" > "$out/stats.json"
"$cli" layout "$mesh" --report "$out/layout_report.json" -o "$out/layout.json" -v
"$cli" atlas "$mesh" -o "$out/atlas.obj" --report "$out/atlas_report.json" --png "$out/atlas.png"
# The bake does not read the atlas's cuts yet (issue 5 `--atlas layout.json`): it uses its trivial
# atlas, one square patch of 8 x 8 texels per face.
"$cli" bake "$mesh" --face-atlas 8 --maps ao,normal --samples 64 -o "$out/bake" -v
"$cli" export "$out/bake" -o "$out/model.glb"
"$cli" render "$out/bake/mesh.obj" --texture "$out/bake/ao.png" --size 512x512 -o "$out/render_ao.png"
echo "demo: outputs in $out"
