#!/usr/bin/env bash
# Regenerates the README's speed-against-accuracy charts: each scene's sweep runs in a
# scratch directory (its per-run trajectories stay there) and its results.csv, report.txt,
# plotted.json and charts (PNG, SVG) are copied to data/charts/NAME/.
#   bash data/charts/make.sh [BUILD_DIR] [NAME...]      (after `bash quickstart.sh demo`)
# The stiff sheet's sweep dominates (minutes on 2 cores); the others take seconds. Figure 5's
# reference is backward Euler (Newton): BDF2 with contact is stopped by the energy balance.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
shift || true
malha=$build/malha
scenes=data/scenes
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
export OPENBLAS_NUM_THREADS=1

sweep() {  # NAME SCENE ARGS...
  local name=$1 scene=$2
  shift 2
  if [ -n "$only" ] && [[ " $only " != *" $name "* ]]; then return; fi
  echo "== $name"
  "$malha" sweep "$scene" --out "$scratch/$name" "$@"
  rm -rf "data/charts/$name"
  mkdir -p "data/charts/$name"
  cp "$scratch/$name/results.csv" "$scratch/$name/charts/report.txt" "$scratch/$name/charts/plotted.json" \
     "$scratch/$name"/charts/*.png "$scratch/$name"/charts/*.svg "data/charts/$name/"
}
only="$*"

sweep figure1 $scenes/figure1_two_fixed_points.json \
  --dt 0.001,0.002,0.004,0.008,0.016 --duration 1.6
sweep figure1_stability $scenes/figure1_two_fixed_points.json \
  --eta 0.03,0.3,3,30 --dt 0.001,0.002,0.004,0.008,0.016,0.032 --duration 0.96 --samples 2 --no-reference
sweep pressurised_sphere $scenes/pressurised_sphere.json \
  --dt 0.001,0.002,0.004,0.008,0.016 --duration 1.6
sweep figure5_contact $scenes/figure5_plane_onto_sphere.json \
  --dt 0.00125,0.0025,0.005,0.01 --duration 1.2 --reference-method implicit --reference-dt 0.000078125
sweep stiff_sheet_64 $scenes/stiff_sheet_64.json \
  --integrators explicit,paper,implicit:bdf2,quasi_newton,quasi_newton:bdf2 \
  --dt 0.00025,0.0005,0.001,0.0025,0.005 --duration 0.5 --samples 2 \
  --reference-method quasi_newton:bdf2 --reference-dt 0.0000625

# The Python example's chart (a sweep of eta from Python; needs the build's Python package).
if [ -z "$only" ] || [[ " $only " == *" python_eta_sweep "* ]]; then
  echo "== python_eta_sweep"
  PYTHONPATH=$build/python /usr/bin/python3 apps/examples/eta_sweep.py data/charts/python_eta_sweep.png
fi
