#!/usr/bin/env bash
# data/meshes is what its documented command makes: regenerate every mesh elsewhere with
# data/meshes/make.sh and compare, token by token, numbers to 1e-12 (another libm may round the
# last digit of a sine differently; the faces, counts and vt indices must be the same).
set -euo pipefail
malha=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
bash "$source/data/meshes/make.sh" "$malha" "$work" > /dev/null
count=0
for f in "$source"/data/meshes/*.obj "$source"/data/meshes/*.off; do
  /usr/bin/python3 - "$f" "$work/$(basename "$f")" <<'PY' || exit 1
import sys
a, b = (open(p).read().split() for p in sys.argv[1:3])
def same(x, y):
    if x == y:
        return True
    try:
        u, v = float(x), float(y)
    except ValueError:
        return False
    return ('.' in x or 'e' in x) and abs(u - v) <= 1e-12 * max(1.0, abs(u))
if len(a) != len(b) or not all(same(x, y) for x, y in zip(a, b)):
    print(f"FAIL: {sys.argv[1]} differs from what make.sh writes")
    sys.exit(1)
PY
  count=$((count + 1))
done
[ "$(ls "$work" | wc -l)" -eq "$count" ] || { echo "FAIL: make.sh writes $(ls "$work" | wc -l) files, data/meshes has $count"; exit 1; }
echo "all $count meshes in data/meshes are what make.sh writes"
