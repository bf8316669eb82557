#!/usr/bin/env bash
# Builds everything (library tests, infrastructure tests, examples, benchmarks) in
# ./build-test and runs the whole ctest suite, then the doctest suite again under
# ASan/UBSan in ./build-test-asan and built by clang in ./build-test-clang. This is what CI runs.
# Works on a fresh Debian machine: missing packages are installed with apt-get.
#
#   bash scripts/test.sh
# Environment: ANIM_BUILD_DIR (default build-test), ANIM_BUILD_TYPE (default Release, the
# configuration demo.sh and the benchmarks use, so optimiser-only warnings fail here too),
# ANIM_SANITIZE=0 / ANIM_CLANG=0 to skip the sanitizer / clang pass, ANIM_FUZZ_SECONDS
# (default 20) for the fuzzers' budget each, 0 to skip them.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

# Each stage prints how long it took, so a slow CI run shows where its time went.
stage_start=$SECONDS
stage_done() { echo "== test.sh: $1 took $((SECONDS - stage_start)) s (total $SECONDS s)"; stage_start=$SECONDS; }

# libtbb-dev is optional for users; installed here so the oneTBB executor adapter is tested.
anim_require_packages cmake make g++ libglm-dev libboost-dev doctest-dev libbenchmark-dev libtbb-dev
# The importers' optional dependencies and the real files their tests read (anim/io).
anim_require_packages libassimp-dev assimp-testmodels libtinygltf-dev
# OpenSceneGraph (its scene adapter) and libstb-dev (the demo's pictures, run by ctest as
# example_demo).
anim_require_packages libopenscenegraph-dev libstb-dev

# Formatting first: it takes seconds and names the files to fix (scripts/format.sh).
anim_require_packages clang-format
bash scripts/format.sh --check

build_dir="${ANIM_BUILD_DIR:-build-test}"
jobs="$(anim_jobs)"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${ANIM_BUILD_TYPE:-Release}" \
    -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=ON -DANIM_BUILD_BENCHMARKS=ON -DANIM_INSTALL=ON
cmake --build "$build_dir" -j "$jobs"
stage_done "configure and Release build"
cd "$build_dir"
ctest --output-on-failure -j "$jobs"
stage_done "ctest"
cd "$ANIM_ROOT"

# The API reference: Doxygen over the public headers, warnings as errors (docs/Doxyfile).
anim_require_packages doxygen
doxygen docs/Doxyfile
stage_done "Doxygen"
echo "API reference: $ANIM_ROOT/build-docs/html/index.html"

# The doctest suite once more under AddressSanitizer and UndefinedBehaviorSanitizer (Debug),
# so memory errors and UB fail the run even where the optimised build happens to pass.
# ANIM_SANITIZE=0 skips it.
if [ "${ANIM_SANITIZE:-1}" != "0" ]; then
    asan_dir="${build_dir}-asan"
    cmake -S . -B "$asan_dir" -DCMAKE_BUILD_TYPE=Debug \
        -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
        -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=OFF -DANIM_BUILD_BENCHMARKS=OFF -DANIM_INSTALL=OFF
    cmake --build "$asan_dir" -j "$jobs" --target anim_tests
    stage_done "sanitizer build"
    # Leaks inside third-party libraries (assimp, on files it fails to read) are not ours:
    # tests/lsan_suppressions.txt names them.
    LSAN_OPTIONS="suppressions=$ANIM_ROOT/tests/lsan_suppressions.txt${LSAN_OPTIONS:+:$LSAN_OPTIONS}" \
        "$asan_dir/tests/anim_tests"
    stage_done "sanitizer tests"
fi

# The doctest suite once more built by clang (warnings as errors there too), so the headers
# stay portable beyond g++. Unoptimised, with assertions on: clang's warnings do not depend on
# the optimiser, and -O0 compiles a test unit about 4x faster than -O3 (20 s against 80 s of
# CPU for the largest one). The docs' snippets are built here too: they instantiate the
# controller under the strict warnings (-Wconversion, -Wdouble-promotion), which clang applies
# in places g++ does not. ANIM_CLANG=0 skips it.
if [ "${ANIM_CLANG:-1}" != "0" ]; then
    anim_require_packages clang
    clang_dir="${build_dir}-clang"
    CXX=clang++ cmake -S . -B "$clang_dir" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O0 \
        -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=OFF -DANIM_BUILD_BENCHMARKS=OFF -DANIM_INSTALL=OFF
    cmake --build "$clang_dir" -j "$jobs" --target anim_tests anim_header_check anim_doc_snippets
    stage_done "clang build"
    "$clang_dir/tests/anim_tests"
    stage_done "clang tests"
fi

# The libFuzzer targets (fuzz/, clang only: controller, snapshot, ani, bvh, glb), each for a
# short fixed budget from an empty corpus plus the committed starting inputs: a crash or
# broken invariant fails the run. Long runs are by hand (docs/fuzzing.md).
fuzz_seconds="${ANIM_FUZZ_SECONDS:-15}"
# ANIM_FUZZ=0 (or ANIM_FUZZ_SECONDS=0) skips them.
if [ "${ANIM_CLANG:-1}" != "0" ] && [ "${ANIM_FUZZ:-1}" != "0" ] && [ "$fuzz_seconds" != "0" ]; then
    anim_require_packages clang libclang-rt-14-dev
    fuzz_dir="${build_dir}-fuzz"
    CXX=clang++ cmake -S . -B "$fuzz_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANIM_BUILD_FUZZERS=ON \
        -DANIM_BUILD_TESTS=OFF -DANIM_BUILD_EXAMPLES=OFF -DANIM_BUILD_BENCHMARKS=OFF -DANIM_INSTALL=OFF
    cmake --build "$fuzz_dir" -j "$jobs"
    stage_done "fuzzer build"
    for fuzzer in "$fuzz_dir"/fuzz/*_fuzz; do
        [ -x "$fuzzer" ] || continue
        corpus="$fuzz_dir/corpus/$(basename "$fuzzer")"
        mkdir -p "$corpus"
        # Committed starting inputs (fuzz/corpus/<name>) start the search where the format is valid.
        seeds="fuzz/corpus/$(basename "$fuzzer" _fuzz)"
        [ -d "$seeds" ] || seeds=""
        if [ "$(basename "$fuzzer")" = glb_fuzz ]; then
            # Starting inputs for the GLB reader: the small binary glTF files of assimp-testmodels.
            models_dir="$(sed -n 's/^ANIM_ASSIMP_MODELS_DIR:PATH=//p' "$fuzz_dir/CMakeCache.txt")"
            if [ -d "$models_dir/glTF2" ]; then
                find "$models_dir/glTF2" -name '*.glb' -size -200k -exec cp {} "$corpus/" \;
            fi
        fi
        # A fixed random start value (-seed=1) makes the short run repeatable: the same inputs in the same order on
        # every machine (a slower one stops earlier in the same sequence).
        "$fuzzer" -seed=1 -max_total_time="$fuzz_seconds" -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$fuzz_dir/" \
            "$corpus" ${seeds:+"$seeds"}
    done
    stage_done "fuzzing"
fi
