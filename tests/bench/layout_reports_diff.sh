#!/bin/bash
# Layout identity check (issue 3): runs `rectatlas layout` with two binaries on every corpus mesh
# and compares the reports (minus their `seconds`) and the layout JSONs byte for byte, plus the
# exit codes. Speed work on core/layout must leave every one identical.
# Usage: tests/bench/layout_reports_diff.sh BEFORE_BIN AFTER_BIN OUT_DIR [CORPUS_DIR]
set -u
before=$1 after=$2 out=$3 corpus=${4:-/work/shared/corpus}
run() {  # BIN DIR
  mkdir -p "$2"
  : > "$2/rc.txt"
  for f in "$corpus"/*.obj "$corpus"/*.ply; do
    n=$(basename "$f"); n=${n%.*}
    "$1" layout "$f" --report "$2/$n.full.json" -o "$2/$n.layout.json" > /dev/null 2> "$2/$n.err"
    echo "$n rc=$?" >> "$2/rc.txt"
    python3 -c "import json,sys; j=json.load(open(sys.argv[1])); j.pop('seconds',None); print(json.dumps(j,indent=1,sort_keys=True))" \
      "$2/$n.full.json" > "$2/$n.report.json" 2> /dev/null
  done
}
run "$before" "$out/before"
run "$after" "$out/after"
diffs=0 meshes=0
for f in "$out/before"/*.report.json "$out/before"/*.layout.json "$out/before/rc.txt"; do
  case $f in *.report.json) meshes=$((meshes + 1)) ;; esac
  cmp -s "$f" "$out/after/$(basename "$f")" || { echo "differs: $(basename "$f")"; diffs=$((diffs + 1)); }
done
echo "$meshes meshes, $diffs files differ"
[ "$diffs" -eq 0 ]
