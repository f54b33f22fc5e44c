#!/usr/bin/env bash
# Malha quick start on Debian 12, as root (or with sudo available):
#   bash quickstart.sh demo   install what is missing, build, run the main job on a default scene
#   bash quickstart.sh test   install what is missing, build, run the whole test suite, then the
#                             same suite built with AddressSanitizer and UBSan, and each reader's
#                             fuzzer for a few seconds (clang's libFuzzer)
set -euo pipefail
cd "$(dirname "$0")"

# The demo builds the program and runs one scene: a compiler, CMake and the libraries it links
# (Eigen, CGAL, SuiteSparse, zlib for compressed ParaView frames, CLI11, nlohmann-json), and
# libopenblas0-pthread: Debian's alternatives then give CHOLMOD an optimized BLAS in place of the
# reference one (the measured speeds assume it).
demo_packages=(build-essential cmake libeigen3-dev libcgal-dev libsuitesparse-dev zlib1g-dev libcli11-dev
               nlohmann-json3-dev libopenblas0-pthread)
# The tests add: GoogleTest and Google Benchmark; clang, its sanitizer and libFuzzer runtime and
# libomp-14-dev (the sanitizer build's kernels run threaded as the release build's do);
# python3-meshio (the tests read the ParaView frames back with a real reader); libjs-three and
# chromium (`malha view` inlines three.js, `malha render` and the viewer's tests draw through
# headless Chromium; python3-pil reads the pictures back); python3-matplotlib (a sweep's charts);
# parallel (GNU parallel, the launcher the tests run a sweep's manifest with); pkgconf (the
# installed package's test builds a program from malha.pc); pybind11-dev, python3-pybind11,
# python3-dev and python3-pytest (the Python package and its tests); strace (the test that
# frames and logs are fsynced).
test_packages=("${demo_packages[@]}" libgtest-dev libbenchmark-dev clang libclang-rt-14-dev libomp-14-dev pkgconf strace
               python3-meshio python3-numpy libjs-three chromium python3-pil python3-matplotlib parallel
               pybind11-dev python3-pybind11 python3-pytest python3-dev)

# install_missing PACKAGE...: apt-get installs those not installed yet.
install_missing() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "quickstart: installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
  fi
}

build() {
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
  cmake --build build -j "$(nproc)"
}

# Seed checkpoints for fuzz_checkpoint: Figure 1 with each integrator's history (BDF2's steps,
# reused factors), written by the release build.
checkpoint_corpus() {
  local corpus=$1 work=build-san/checkpoint_runs name keys
  mkdir -p "$work"
  for name in paper explicit implicit quasi_newton quasi_newton_newton; do
    case $name in
      paper | explicit) keys="\"integrator\": \"$name\"" ;;
      quasi_newton_newton) keys='"integrator": "quasi_newton", "initial_hessian": "newton", "time_scheme": "bdf2"' ;;
      *) keys="\"integrator\": \"$name\", \"time_scheme\": \"bdf2\"" ;;
    esac
    sed "1s/{/{$keys, /" data/scenes/figure1_two_fixed_points.json > "$work/$name.json"
    ./build/malha simulate "$work/$name.json" --out "$work/$name" --overwrite --steps 3 --checkpoint-every 3 --quiet
    cp "$work/$name/checkpoint.json" "$corpus/$name.json"
  done
}

# Seed for fuzz_result: the three results of the sweep its harness plans, joined as it reads them.
result_corpus() {
  local corpus=$1 work=build-san/result_sweep
  rm -rf "$work"
  ./build/malha sweep tests/fuzz/result_scene.json --out "$work" --integrators explicit --dt 0.01 --samples 2 --no-charts --quiet
  { cat "$work/runs/0000/result.json"; echo ----; cat "$work/runs/0001/result.json"; echo ----; cat "$work/runs/0002/result.json"; } \
    > "$corpus/sweep.json"
}

# Seeds for fuzz_vtu: a frame of Figure 5 (an obstacle, so seam-free cells and fields) in each
# encoding.
vtu_corpus() {
  local corpus=$1 work=build-san/vtu_runs encoding
  mkdir -p "$work"
  for encoding in binary ascii; do
    sed "s/\"output\": {/\"output\": {\"formats\": [\"vtu\"], \"vtu_encoding\": \"$encoding\", /" \
      data/scenes/figure5_plane_onto_sphere.json > "$work/$encoding.json"
    ./build/malha simulate "$work/$encoding.json" --out "$work/$encoding" --overwrite --steps 6 --quiet
    cp "$work/$encoding/frame_00001.vtu" "$corpus/$encoding.vtu"
  done
}

case "${1:-}" in
  demo)
    install_missing "${demo_packages[@]}"
    build -DMALHA_BUILD_TESTS=OFF -DMALHA_BUILD_BENCHMARKS=OFF
    ./build/malha simulate data/scenes/figure4_sphere_stays_closed.json --out out/figure4 --overwrite
    ;;
  test)
    install_missing "${test_packages[@]}"
    build -DMALHA_WERROR=ON -DMALHA_BUILD_TESTS=ON -DMALHA_BUILD_BENCHMARKS=ON
    ctest --test-dir build --output-on-failure -j "$(nproc)"
    # The same suite under AddressSanitizer and UBSan, with clang so that the readers' libFuzzer
    # harnesses build too; then each harness for a few seconds from a seed corpus of data/.
    # Shared libraries here, so that BUILD_SHARED_LIBS=ON passes the same suite.
    CC=clang CXX=clang++ cmake -S . -B build-san -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMALHA_FUZZ=ON -DBUILD_SHARED_LIBS=ON \
      -DMALHA_BUILD_TESTS=ON -DMALHA_BUILD_BENCHMARKS=OFF
    cmake --build build-san -j "$(nproc)"
    # The four longest convergence studies (the uv torus alone took 931 of the sanitized suite's
    # 2,681 test-seconds, 36 s in release) and the self-contact's three longest scenes (200 s
    # under ASan; their code paths all run in smaller tests here) run in the release suite only.
    long_physics='Collision.NoNodeEverEndsInsideAClosedObstacle|MeshSurfaces.IrregularSphereRefinedConvergesToTheTensionLawRadius'
    long_physics+='|MeshSurfaces.UvMappedGridGivesTheGridStencilResultAtEveryResolution'
    long_physics+='|MeshSurfaces.AnisotropicBendingOnAUvTorusConvergesToTheGridTorus'
    long_physics+='|SelfContactOracle.ADroppedSheetNeverCrossesNorComesWithinHalfTheThickness'
    long_physics+='|SelfContactOracle.ASheetDrapedOverASphereFoldsWithoutIntersecting'
    long_physics+='|SelfContactScenes.CoulombHoldsBelowTheFrictionAngleAndSlidesAbove'
    ctest --test-dir build-san --output-on-failure -j "$(nproc)" -E "$long_physics"
    for reader in off obj scene checkpoint summary result vtu; do
      corpus=build-san/corpus_$reader
      mkdir -p "$corpus"
      case $reader in
        off) cp data/*.off data/malformed/*.off "$corpus"/ ;;
        obj) cp data/*.obj data/malformed/*.obj "$corpus"/ ;;
        scene) cp data/scenes/*.json data/malformed/*.json "$corpus"/ ;;
        checkpoint) checkpoint_corpus "$corpus" ;;
        # The summaries of the checkpoint seeds' runs (made just before).
        summary) for run in build-san/checkpoint_runs/*/; do cp "$run/summary.json" "$corpus/$(basename "$run").json"; done ;;
        result) result_corpus "$corpus" ;;
        vtu) vtu_corpus "$corpus" ;;
      esac
      log=build-san/fuzz_$reader.log
      if ! ./build-san/fuzz_$reader -max_total_time="${MALHA_FUZZ_SECONDS:-10}" -rss_limit_mb=2048 -timeout=10 \
           "$corpus" > "$log" 2>&1; then
        tail -n 60 "$log"
        echo "quickstart: fuzz_$reader found a failure (its input is in the current directory)" >&2
        exit 1
      fi
      echo "fuzz_$reader: $(grep -E '^#[0-9]+[[:space:]]+DONE' "$log")"
    done
    ;;
  *)
    echo "usage: bash quickstart.sh demo|test" >&2
    exit 2
    ;;
esac
