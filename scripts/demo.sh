#!/usr/bin/env bash
# Builds anim's examples in Release mode in ./build and runs the demo: a motion-capture clip
# (01_01.bvh from assimp-testmodels) cross-faded and layered, drawn into PNG pictures in
# ./build/demo-output. Works on a fresh Debian machine: missing packages are installed with
# apt-get.
#
#   bash scripts/demo.sh
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# assimp-testmodels ships the clip (read by anim/io/bvh.hpp), stb writes the PNGs; assimp
# builds the assimp_scene example next to it.
anim_require_packages cmake make g++ libglm-dev libboost-dev libassimp-dev assimp-testmodels libstb-dev

build_dir="${ANIM_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
    -DANIM_BUILD_EXAMPLES=ON -DANIM_BUILD_TESTS=OFF -DANIM_BUILD_BENCHMARKS=OFF
cmake --build "$build_dir" -j "$(anim_jobs)"

# Without the demo's dependencies the synthetic demo (hand-made keys, text only) runs instead.
for demo in demo synthetic_demo; do
    if [ -x "$build_dir/examples/$demo" ]; then
        echo "== $build_dir/examples/$demo"
        exec "$build_dir/examples/$demo"
    fi
done
echo "error: no demo executable found in $build_dir/examples" >&2
exit 1
