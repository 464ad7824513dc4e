#!/usr/bin/env bash
# The issue-3 layout table: `rectatlas layout --report` on every corpus mesh (*.obj, *.ply, not
# bake_*), one line per mesh: patches, mcg_patches, singularity_reduction, valid; with a second
# binary, the same figures side by side (before -> after) and the meshes whose patch count rose.
# Usage: tests/bench/layout_corpus_table.sh RECTATLAS [OUT_DIR] [BASELINE_RECTATLAS]
# (OUT_DIR default out/layout-table; JOBS=N in the environment runs N meshes at once, default 2).
# Not run by CTest: about two minutes.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=$1
out=${2:-$root/out/layout-table}
base=${3:-}
corpus=$root/../shared/corpus
run() {  # run BINARY DIR
  mkdir -p "$2"
  for f in "$corpus"/*.obj "$corpus"/*.ply; do
    n=$(basename "$f"); case $n in bake_*) continue ;; esac
    echo "$f"
  done | xargs -P "${JOBS:-2}" -I{} sh -c \
    'n=$(basename "$1"); n=${n%.*}; "$2" layout "$1" --report "$3/$n.json" > /dev/null 2> "$3/$n.err"; echo $? > "$3/$n.rc"' \
    _ {} "$1" "$2"
}
run "$bin" "$out/after"
[ -n "$base" ] && run "$base" "$out/before"
python3 - "$out" "$base" <<'PY'
import glob, json, os, sys
out, base = sys.argv[1], sys.argv[2]
def load(d):
    r = {}
    for f in sorted(glob.glob(d + '/*.rc')):
        n = os.path.basename(f)[:-3]
        try:
            j = json.load(open(d + '/' + n + '.json'))
            r[n] = (j['patches'], j['mcg_patches'], j['singularity_reduction'], j['valid'])
        except Exception:
            r[n] = None
    return r
after = load(out + '/after')
before = load(out + '/before') if base else {}
rose = []
print('mesh\tpatches\tmcg_patches\treduction\tvalid' if not base else
      'mesh\tpatches before -> after\tmcg_patches\treduction before -> after\tvalid')
for n, a in after.items():
    if a is None:
        print(f'{n}\tFAILED'); continue
    b = before.get(n)
    if not base:
        print(f'{n}\t{a[0]}\t{a[1]}\t{a[2]:.3f}\t{a[3]}')
    elif b is None:
        print(f'{n}\t? -> {a[0]}\t{a[1]}\t? -> {a[2]:.3f}\t{a[3]}')
    else:
        print(f'{n}\t{b[0]} -> {a[0]}\t{a[1]}\t{b[2]:.3f} -> {a[2]:.3f}\t{a[3]}')
        if a[0] > b[0]: rose.append(n)
if base: print('patch count rose on:', ', '.join(rose) if rose else 'none')
PY
