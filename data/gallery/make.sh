#!/usr/bin/env bash
# Regenerates the README's gallery: each of the paper's figures as Malha reproduces it and the
# data/meshes scenes and the self-contact scenes, the
# last frame of the figure's scene drawn by `malha render` (the viewer page, headless
# Chromium). Run from the repository after building:  bash data/gallery/make.sh [build/malha]
set -euo pipefail
cd "$(dirname "$0")/../.."
malha=${1:-build/malha}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for scene in figure1_two_fixed_points figure2_cylinder_opens figure3_sphere_unrolls figure3_sphere_welded \
             figure4_sphere_stays_closed figure5_plane_onto_sphere figure6_constant_beta \
             mesh_hang_irregular_sphere mesh_drop_genus2 mesh_inflate_uv_sphere mesh_drape_uv_sheet \
             self_strip_piles_up self_sheet_folds_over_sphere self_sphere_crushed self_cylinder_twists self_sheet_on_blade; do
  "$malha" simulate "data/scenes/$scene.json" --out "$work/$scene" --quiet
  last=$(( $(sed -n 's/^ *"frames": \([0-9]*\),$/\1/p' "$work/$scene/summary.json") - 1 ))
  "$malha" render "$work/$scene" --frame "$last" --width 480 --height 360 --out "data/gallery/$scene.png" > /dev/null
  echo "data/gallery/$scene.png: frame $last"
done
# A strip for print: Figure 5's first 1.2 s on one colour range, with its bar, times and title.
"$malha" render "$work/figure5_plane_onto_sphere" --frames 0,10,20,40 --field contact_distance --width 1200 --height 360 \
  --title "Figure 5: a sheet with one fixed corner falls onto a sampled sphere" --out data/gallery/render_strip.png > /dev/null
echo "data/gallery/render_strip.png: frames 0, 10, 20, 40"
