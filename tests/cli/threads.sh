#!/usr/bin/env bash
# threads.sh MALHA SCENES WORK: the stiff sheets (64^2 and 128^2: enough cells for the kernels
# to take the threads), Figures 1, 4 and 5, two mesh scenes (small: they run on one thread
# whatever is asked) and a sheet draped over a mesh blade (the self-contact pass, the blade's
# faces in it) on 1, 2 and 4 threads write the same frames and logs, byte for byte
# (solver/parallel.hpp: the kernels add each DOF's contributions in one fixed order whatever
# the thread count).
set -euo pipefail
malha=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
compared=0
for scene in stiff_sheet_64:8 stiff_sheet_128:2 figure1_two_fixed_points:60 figure4_sphere_stays_closed:60 \
             figure5_plane_onto_sphere:120 mesh_hang_irregular_sphere:20 mesh_inflate_uv_sphere:20 \
             self_sheet_on_blade:60; do
  name=${scene%%:*} steps=${scene##*:}
  for t in 1 2 4; do
    "$malha" simulate "$scenes/$name.json" --out "$work/$name.$t" --steps "$steps" --every 2 --threads "$t" --quiet
    grep -q "\"threads\": $t" "$work/$name.$t/summary.json" || { echo "FAIL: $name: summary.json does not say threads $t"; exit 1; }
  done
  for t in 2 4; do
    for f in "$work/$name.1"/*; do
      base=$(basename "$f")
      case $base in summary.json|.malha-*) continue ;; esac
      cmp -s "$f" "$work/$name.$t/$base" || { echo "FAIL: $name: $base differs between 1 and $t threads"; exit 1; }
      compared=$((compared + 1))
    done
  done
done
[ "$compared" -gt 100 ] || { echo "FAIL: only $compared files compared"; exit 1; }
echo "$compared files the same on 1, 2 and 4 threads"
