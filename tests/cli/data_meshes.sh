#!/usr/bin/env bash
# data/meshes is what its documented command makes: regenerate every mesh elsewhere with
# data/meshes/make.sh and compare byte for byte.
set -euo pipefail
malha=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
bash "$source/data/meshes/make.sh" "$malha" "$work" > /dev/null
count=0
for f in "$source"/data/meshes/*.obj "$source"/data/meshes/*.off; do
  cmp "$f" "$work/$(basename "$f")" || { echo "FAIL: $(basename "$f") differs from what make.sh writes"; exit 1; }
  count=$((count + 1))
done
[ "$(ls "$work" | wc -l)" -eq "$count" ] || { echo "FAIL: make.sh writes $(ls "$work" | wc -l) files, data/meshes has $count"; exit 1; }
echo "all $count meshes in data/meshes are what make.sh writes"
