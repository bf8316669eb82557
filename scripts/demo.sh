#!/usr/bin/env bash
# Builds anim's examples in Release mode in ./build and runs the demo.
# Works on a fresh Debian machine: missing packages are installed with apt-get.
#
#   bash scripts/demo.sh
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

anim_require_packages cmake make g++ libglm-dev libboost-dev

build_dir="${ANIM_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
    -DANIM_BUILD_EXAMPLES=ON -DANIM_BUILD_TESTS=OFF -DANIM_BUILD_BENCHMARKS=OFF
cmake --build "$build_dir" -j "$(anim_jobs)"

for demo in demo sample_animation; do
    if [ -x "$build_dir/examples/$demo" ]; then
        echo "== $build_dir/examples/$demo"
        exec "$build_dir/examples/$demo"
    fi
done
echo "error: no demo executable found in $build_dir/examples" >&2
exit 1
