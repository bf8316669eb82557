#!/usr/bin/env bash
# Builds everything (library tests, infrastructure tests, examples, benchmarks) in
# ./build-test and runs the whole ctest suite, then the doctest suite again under
# ASan/UBSan in ./build-test-asan and built by clang in ./build-test-clang. This is what CI runs.
# Works on a fresh Debian machine: missing packages are installed with apt-get.
#
#   bash scripts/test.sh
# Environment: ANIM_BUILD_DIR (default build-test), ANIM_BUILD_TYPE (default Release, the
# configuration demo.sh and the benchmarks use, so optimiser-only warnings fail here too),
# ANIM_SANITIZE=0 / ANIM_CLANG=0 to skip the sanitizer / clang pass.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# libtbb-dev is optional for users; installed here so the oneTBB executor adapter is tested.
anim_require_packages cmake make g++ libglm-dev libboost-dev doctest-dev libbenchmark-dev libtbb-dev
# The importers' optional dependencies and the real files their tests read (anim/io).
anim_require_packages libassimp-dev assimp-testmodels libtinygltf-dev
# OpenSceneGraph (its scene adapter) and libstb-dev (the demo's pictures, run by ctest as
# example_demo).
anim_require_packages libopenscenegraph-dev libstb-dev

build_dir="${ANIM_BUILD_DIR:-build-test}"
jobs="$(anim_jobs)"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${ANIM_BUILD_TYPE:-Release}" \
    -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=ON -DANIM_BUILD_BENCHMARKS=ON -DANIM_INSTALL=ON
cmake --build "$build_dir" -j "$jobs"
cd "$build_dir"
ctest --output-on-failure -j "$jobs"
cd "$ANIM_ROOT"

# The doctest suite once more under AddressSanitizer and UndefinedBehaviorSanitizer (Debug),
# so memory errors and UB fail the run even where the optimised build happens to pass.
# ANIM_SANITIZE=0 skips it.
if [ "${ANIM_SANITIZE:-1}" != "0" ]; then
    asan_dir="${build_dir}-asan"
    cmake -S . -B "$asan_dir" -DCMAKE_BUILD_TYPE=Debug \
        -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
        -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=OFF -DANIM_BUILD_BENCHMARKS=OFF -DANIM_INSTALL=OFF
    cmake --build "$asan_dir" -j "$jobs" --target anim_tests
    "$asan_dir/tests/anim_tests"
fi

# The doctest suite once more built by clang (warnings as errors there too), so the headers
# stay portable beyond g++. ANIM_CLANG=0 skips it.
if [ "${ANIM_CLANG:-1}" != "0" ]; then
    anim_require_packages clang
    clang_dir="${build_dir}-clang"
    CXX=clang++ cmake -S . -B "$clang_dir" -DCMAKE_BUILD_TYPE=Release \
        -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=OFF -DANIM_BUILD_BENCHMARKS=OFF -DANIM_INSTALL=OFF
    cmake --build "$clang_dir" -j "$jobs" --target anim_tests
    "$clang_dir/tests/anim_tests"
fi

# The binary readers of anim/io (fuzz/*_fuzz.cpp) fuzzed briefly with libFuzzer, where
# clang++ is present: ANIM_FUZZ_SECONDS each (default 15). ANIM_FUZZ=0 skips.
if [ "${ANIM_FUZZ:-1}" != "0" ] && command -v clang++ >/dev/null 2>&1; then
    clang_major="$(clang++ -dumpversion | cut -d. -f1)"
    anim_require_packages "libclang-rt-${clang_major}-dev"
    fuzz_dir="${build_dir}-fuzz"
    CXX=clang++ cmake -S . -B "$fuzz_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANIM_BUILD_FUZZERS=ON \
        -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=OFF -DANIM_BUILD_BENCHMARKS=OFF -DANIM_INSTALL=OFF
    models_dir="$(sed -n 's/^ANIM_ASSIMP_MODELS_DIR:PATH=//p' "$fuzz_dir/CMakeCache.txt")"
    for target in ani_fuzz glb_fuzz; do
        if ! cmake --build "$fuzz_dir" --target help | grep -q "$target"; then
            echo "note: $target not configured (missing dependency), not fuzzed"
            continue
        fi
        cmake --build "$fuzz_dir" -j "$jobs" --target "$target"
        corpus="$fuzz_dir/corpus-$target"
        mkdir -p "$corpus"
        if [ "$target" = ani_fuzz ]; then
            cp fuzz/corpus/ani/* "$corpus/"
        elif [ -n "$models_dir" ] && [ "$models_dir" != "ANIM_ASSIMP_MODELS_DIR-NOTFOUND" ]; then
            find "$models_dir/glTF2" -name '*.glb' -size -200k -exec cp {} "$corpus/" \;
        fi
        (cd "$fuzz_dir" && "./tests/$target" -max_total_time="${ANIM_FUZZ_SECONDS:-15}" -rss_limit_mb=2048 \
            -print_final_stats=1 "corpus-$target")
    done
fi
