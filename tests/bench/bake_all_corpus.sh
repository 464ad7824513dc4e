#!/usr/bin/env bash
# The issue-7 batch benchmark: every public corpus mesh of classes A-D (CATALOG.md) through
# `rectatlas bake-all --batch` with the default options, then the summary table and the count of
# models that exited 0 and whose glTF asset the Khronos validator accepts with no error and no
# warning, and one line per model: exit code, visible_cut_ratio, verify passed, the validator's
# errors and warnings (OUT_DIR/validator.csv), seconds. Usage:
# tests/bench/bake_all_corpus.sh [BUILD_DIR] [OUT_DIR] [JOBS] [MODEL...]
# (defaults build/release, out/bench-bake-all, 1, every class A-D mesh; MODEL: file names of the
# catalogue, e.g. to re-run the failing ones). Not run by CTest: it takes many minutes.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
out=${2:-$root/out/bench-bake-all}
jobs=${3:-1}
shift $(( $# < 3 ? $# : 3 ))
corpus=$root/../shared/corpus
list=$(mktemp)
if [ $# -gt 0 ]; then
  for f in "$@"; do echo "$corpus/$f"; done > "$list"
else
  # Classes A-D from the catalogue's table: | file | class | ...
  awk -F'|' '$3 ~ /^ *[ABCD] *$/ { gsub(/ /, "", $2); print $2 }' "$corpus/CATALOG.md" |
    while read -r f; do echo "$corpus/$f"; done > "$list"
fi
echo "bake_all_corpus: $(wc -l < "$list") models, jobs $jobs, into $out"
start=$(date +%s)
set +e
"$build/cli/rectatlas" bake-all --batch "$list" --jobs "$jobs" -o "$out" -v
code=$?
set -e
seconds=$(( $(date +%s) - start ))
valid=0
echo "folder,errors,warnings" > "$out/validator.csv"
for glb in "$out"/*/model.glb; do
  line=$(node "$root/tests/js/validate_gltf.mjs" "$glb" 2> /dev/null) && valid=$((valid + 1))
  counts=$(echo "$line" | sed -n 's/^{"errors":\([0-9]*\),"warnings":\([0-9]*\).*/\1,\2/p')
  echo "$(basename "$(dirname "$glb")"),${counts:-unreadable,}" >> "$out/validator.csv"
done
column -s, -t < "$out/summary.csv" | cut -c1-220
# model, exit, visible_cut_ratio, verify passed, validator errors/warnings, seconds
awk -F, 'NR == FNR { if (FNR > 1) v[$1] = $2 "/" $3; next }
         FNR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; printf "%-36s %4s %9s %7s %9s %8s\n", "model", "exit", "vis_cut", "verify", "gltf e/w", "seconds"; next }
         { f = $c["folder"]; printf "%-36s %4s %9.4f %7s %9s %8.1f\n", f, $c["exit_code"], $c["visible_cut_ratio"], $c["verify_passed"], (f in v ? v[f] : "-"), $c["seconds"] }' \
    "$out/validator.csv" "$out/summary.csv"
echo "bake_all_corpus: exit $code, $seconds s, $(awk -F, 'NR > 1 && $3 == 0' "$out/summary.csv" | wc -l) models exit 0," \
     "$valid glTF assets validator-clean; page: $out/report.html"
rm -f "$list"
