#!/usr/bin/env bash
# Malha quick start on Debian 12, as root (or with sudo available):
#   bash quickstart.sh demo   install what is missing, build, run the main job on a default scene
#   bash quickstart.sh test   install what is missing, build, run the whole test suite
set -euo pipefail
cd "$(dirname "$0")"

packages=(build-essential cmake libeigen3-dev libcgal-dev libsuitesparse-dev libgtest-dev
          libbenchmark-dev libcli11-dev nlohmann-json3-dev)

install_missing() {
  local missing=()
  for p in "${packages[@]}"; do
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

case "${1:-}" in
  demo)
    install_missing
    build -DMALHA_BUILD_TESTS=OFF -DMALHA_BUILD_BENCHMARKS=OFF
    ./build/malha simulate data/scenes/figure4_sphere_stays_closed.json --out out/figure4 --overwrite
    ;;
  test)
    install_missing
    build -DMALHA_WERROR=ON -DMALHA_BUILD_TESTS=ON -DMALHA_BUILD_BENCHMARKS=ON
    ctest --test-dir build --output-on-failure -j "$(nproc)"
    ;;
  *)
    echo "usage: bash quickstart.sh demo|test" >&2
    exit 2
    ;;
esac
