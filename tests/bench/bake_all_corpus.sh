#!/usr/bin/env bash
# The issue-7 batch benchmark: every public corpus mesh of classes A-D (CATALOG.md) through
# `rectatlas bake-all --batch` with the default options, then the summary table and the count of
# models that exited 0 and whose glTF asset the Khronos validator accepts with no error and no
# warning. Usage: tests/bench/bake_all_corpus.sh [BUILD_DIR] [OUT_DIR] [JOBS]
# (defaults build/release, out/bench-bake-all, 1). Not run by CTest: it takes many minutes.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build/release}
out=${2:-$root/out/bench-bake-all}
jobs=${3:-1}
corpus=$root/../shared/corpus
list=$(mktemp)
# Classes A-D from the catalogue's table: | file | class | ...
awk -F'|' '$3 ~ /^ *[ABCD] *$/ { gsub(/ /, "", $2); print $2 }' "$corpus/CATALOG.md" |
  while read -r f; do echo "$corpus/$f"; done > "$list"
echo "bake_all_corpus: $(wc -l < "$list") models, jobs $jobs, into $out"
start=$(date +%s)
set +e
"$build/cli/rectatlas" bake-all --batch "$list" --jobs "$jobs" -o "$out" -v
code=$?
set -e
seconds=$(( $(date +%s) - start ))
valid=0
for glb in "$out"/*/model.glb; do
  if node "$root/tests/js/validate_gltf.mjs" "$glb" > /dev/null 2>&1; then valid=$((valid + 1)); fi
done
column -s, -t < "$out/summary.csv" | cut -c1-220
echo "bake_all_corpus: exit $code, $seconds s, $(awk -F, 'NR > 1 && $3 == 0' "$out/summary.csv" | wc -l) models exit 0," \
     "$valid glTF assets validator-clean; page: $out/report.html"
rm -f "$list"
