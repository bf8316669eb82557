#!/usr/bin/env bash
# Compile-time figures (docs/benchmarks.md):
#   1. benchmarks/compile_time_tu.cpp (the single header + one controller: play_new, update,
#      evaluate_bones) compiled at -O2 by g++, median of 5 runs; its preprocessed line count;
#   2. with clang++ available, one -ftime-trace of the same unit, summarised (frontend /
#      backend, parsing, template instantiation, code generation);
#   3. unless --no-suite, the whole test suite (target anim_tests) built from scratch with
#      -j$(nproc) in a fresh build directory.
# Usage: scripts/compile_time.sh [--no-suite] [output dir, default build-compile-time]
# Writes the figures to <output dir>/compile_time.txt and prints them.
set -euo pipefail
source "$(dirname "$0")/common.sh"   # moves to the repository root

suite=1
if [ "${1:-}" = "--no-suite" ]; then suite=0; shift; fi
out_dir="${1:-build-compile-time}"
mkdir -p "$out_dir"
out_dir="$(cd "$out_dir" && pwd)"
report="$out_dir/compile_time.txt"
tu=benchmarks/compile_time_tu.cpp
cxx="${CXX:-g++}"
flags=(-std=c++20 -O2 -DNDEBUG -Isingle_include -c "$tu")

now() { date +%s.%N; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

{
    echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
    echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "compiler: $("$cxx" --version | head -n1)"
    echo "unit: $tu ($("$cxx" -std=c++20 -Isingle_include -E -P "$tu" | wc -l) preprocessed lines)"
} | tee "$report"

# Wall time, and the compiler's CPU time (user + system), which a loaded machine inflates far
# less: both are reported, medians of 5 runs.
times=()
cpu=()
TIMEFORMAT='%U %S'
for run in 1 2 3 4 5; do
    start=$(now)
    if ! user_sys=$( { time "$cxx" "${flags[@]}" -o "$out_dir/tu.o" 2>"$out_dir/tu_errors.txt"; } 2>&1 ); then
        cat "$out_dir/tu_errors.txt" >&2
        exit 1
    fi
    times+=("$(awk -v a="$(now)" -v b="$start" 'BEGIN { print a - b }')")
    cpu+=("$(echo "$user_sys" | awk '{ print $1 + $2 }')")
done
printf '%s\n' "${times[@]}" > "$out_dir/tu_times.txt"
printf '%s\n' "${cpu[@]}" > "$out_dir/tu_cpu.txt"
printf '%s -O2, 5 runs, wall (s): %s\n' "$cxx" "$(printf '%.2f ' "${times[@]}")" | tee -a "$report"
printf '%s -O2, 5 runs, cpu (s): %s\n' "$cxx" "$(printf '%.2f ' "${cpu[@]}")" | tee -a "$report"
printf '%s -O2, median wall %.2f s, median cpu %.2f s\n' "$cxx" "$(median < "$out_dir/tu_times.txt")" \
    "$(median < "$out_dir/tu_cpu.txt")" | tee -a "$report"

clang=""
for candidate in clang++ clang++-14; do
    if command -v "$candidate" >/dev/null 2>&1; then clang="$candidate"; break; fi
done
if [ -n "$clang" ]; then
    "$clang" "${flags[@]}" -ftime-trace -o "$out_dir/tu_clang.o"
    # clang writes the trace next to the object file; its "Total ..." events sum each phase (µs).
    python3 - "$out_dir/tu_clang.json" <<'PY' | tee -a "$report"
import json, sys
events = json.load(open(sys.argv[1]))["traceEvents"]
total = {e["name"][6:]: e["dur"] for e in events if e.get("name", "").startswith("Total ")}
whole = total.get("ExecuteCompiler", 0) or 1
print(f"clang -ftime-trace (one run): {whole / 1e6:.2f} s")
for phase in ("Frontend", "Source", "InstantiateClass", "InstantiateFunction", "PerformPendingInstantiations",
              "Backend", "CodeGen Function", "OptModule", "CodeGenPasses"):
    if phase in total:
        print(f"  {phase:30s} {total[phase] / 1e6:6.2f} s  {100 * total[phase] / whole:5.1f} %")
PY
else
    echo "clang++ not found: no -ftime-trace summary" | tee -a "$report"
fi

if [ "$suite" = 1 ]; then
    suite_dir="$out_dir/suite"
    rm -rf "$suite_dir"
    cmake -S . -B "$suite_dir" -DCMAKE_BUILD_TYPE=Release -DANIM_BUILD_TESTS=ON -DANIM_BUILD_EXAMPLES=OFF \
        -DANIM_BUILD_BENCHMARKS=OFF -DANIM_INSTALL=OFF >/dev/null
    start=$(now)
    user_sys=$( { time cmake --build "$suite_dir" -j "$(anim_jobs)" --target anim_tests >/dev/null; } 2>&1 )
    printf 'test suite (anim_tests, Release, -j%s, from scratch): wall %.1f s, cpu %.1f s\n' "$(anim_jobs)" \
        "$(awk -v a="$(now)" -v b="$start" 'BEGIN { print a - b }')" "$(echo "$user_sys" | tail -n1 | awk '{ print $1 + $2 }')" \
        | tee -a "$report"
fi
echo "written: $report"
