#!/usr/bin/env bash
# Regenerates data/meshes: closed (and two open) meshes of the kinds users import, written by
# `malha generate` as modelling tools write them. Run from the repository after building:
#   bash data/meshes/make.sh [build/malha] [output directory, data/meshes by default]
# (the test cli.data_meshes_are_current writes them elsewhere and compares them byte for byte).
set -euo pipefail
cd "$(dirname "$0")/../.."
malha=${1:-build/malha}
out=${2:-data/meshes}
# Exporter-style UV-mapped grids: seam and pole vertices duplicated, vt on every corner.
"$malha" generate sphere   --rows 17 --cols 24 --radius 0.5             --out $out/uv_sphere.obj   --overwrite
"$malha" generate torus    --rows 12 --cols 32 --radius 0.5 --tube 0.2  --out $out/uv_torus.obj    --overwrite
"$malha" generate cylinder --rows 9  --cols 24 --radius 0.3 --height 1  --out $out/uv_cylinder.obj --overwrite
"$malha" generate plane    --rows 17 --cols 17 --width 1 --length 1     --out $out/uv_sheet.obj    --overwrite
# No texture coordinates: an irregular triangle mesh (valences 3 to 11), a genus-2 surface and
# a quad-dominant sphere.
"$malha" generate irregular_sphere --level 10 --radius 0.5 --seed 7     --out $out/irregular_sphere.obj --overwrite
"$malha" generate genus2   --level 3 --width 1                          --out $out/genus2.off      --overwrite
"$malha" generate quad_sphere --level 8 --radius 0.5 --triangles 0.15   --out $out/quad_sphere.obj --overwrite
