#!/usr/bin/env bash
# Builds everything (library tests, infrastructure tests, examples, benchmarks) in
# ./build-test and runs the whole ctest suite. This is what CI runs.
# Works on a fresh Debian machine: missing packages are installed with apt-get.
#
#   bash scripts/test.sh
# Environment: ANIM_BUILD_DIR (default build-test), ANIM_BUILD_TYPE (default Release, the
# configuration demo.sh and the benchmarks use, so optimiser-only warnings fail here too).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

anim_require_packages cmake make g++ libglm-dev libboost-dev doctest-dev libbenchmark-dev

build_dir="${ANIM_BUILD_DIR:-build-test}"
jobs="$(anim_jobs)"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${ANIM_BUILD_TYPE:-Release}" \
    -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=ON -DANIM_BUILD_BENCHMARKS=ON -DANIM_INSTALL=ON
cmake --build "$build_dir" -j "$jobs"
cd "$build_dir"
ctest --output-on-failure -j "$jobs"
