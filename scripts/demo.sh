#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job on the bundled default scene:
# `rectatlas bake-all` = atlas + bake (AO + normals) + seam verification + glTF export + renders,
# outputs in one folder, out/demo/ (override: scripts/demo.sh [MESH] [OUTDIR]). Open
# out/demo/report.html to look at the result; out/demo/model.glb is the game-ready asset.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mesh=${1:-$root/scenes/spot_control_mesh.obj}
out=${2:-$root/out/demo}
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh" release
cli="$root/build/release/cli/rectatlas"
mkdir -p "$out"
"$cli" stats "$mesh" | tee "$out/stats.txt"
"$cli" bake-all "$mesh" -o "$out" -v
echo "demo: outputs in $out (report: $out/report.html)"
