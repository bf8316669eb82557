#!/usr/bin/env bash
# Compile-time figures (docs/benchmarks.md):
#   1. benchmarks/compile_time_tu.cpp (the single header + one controller: play_new, update,
#      evaluate_bones) compiled at -O2 by g++, median of 5 runs, header-only and with
#      -DANIM_SEPARATE_COMPILATION (alternating); its preprocessed line count; the one-off cost
#      of the implementation unit of separate compilation (median of 3);
#      the functions left in each object file (nm: count, bytes, std::variant machinery);
#      separate compilation again, alternating with the same unit using a precompiled single
#      header (and the one-off cost of precompiling it);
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
# less: both are reported, medians of 5 runs. The two build modes (docs/build_modes.md) are
# compiled alternately, so that both see the same load: header-only, and the same unit with
# -DANIM_SEPARATE_COMPILATION (the controller, animation, tracks and scene left to the
# implementation unit).
TIMEFORMAT='%U %S'
# compile <tag> <flags...>: one compile; appends wall and cpu seconds to <out_dir>/<tag>_{times,cpu}.txt
compile() {
    local tag="$1" start user_sys
    shift
    start=$(now)
    if ! user_sys=$( { time "$cxx" "$@" 2>"$out_dir/${tag}_errors.txt"; } 2>&1 ); then
        cat "$out_dir/${tag}_errors.txt" >&2
        exit 1
    fi
    awk -v a="$(now)" -v b="$start" 'BEGIN { print a - b }' >> "$out_dir/${tag}_times.txt"
    echo "$user_sys" | awk '{ print $1 + $2 }' >> "$out_dir/${tag}_cpu.txt"
}
report() {
    local tag="$1" label="$2"
    printf '%s, %s runs, wall (s): %s\n' "$label" "$(wc -l < "$out_dir/${tag}_cpu.txt")" \
        "$(xargs printf '%.2f ' < "$out_dir/${tag}_times.txt")" | tee -a "$report"
    printf '%s, %s runs, cpu (s): %s\n' "$label" "$(wc -l < "$out_dir/${tag}_cpu.txt")" \
        "$(xargs printf '%.2f ' < "$out_dir/${tag}_cpu.txt")" | tee -a "$report"
    printf '%s: median wall %.2f s, median cpu %.2f s\n' "$label" "$(median < "$out_dir/${tag}_times.txt")" \
        "$(median < "$out_dir/${tag}_cpu.txt")" | tee -a "$report"
}
rm -f "$out_dir"/{tu,tu_separate,implementation,pch,pch_unit,tu_separate_again}_{times,cpu}.txt
for run in 1 2 3 4 5; do
    compile tu "${flags[@]}" -o "$out_dir/tu.o"
    compile tu_separate "${flags[@]}" -DANIM_SEPARATE_COMPILATION -o "$out_dir/tu_separate.o"
done
report tu "$cxx -O2, header-only"
report tu_separate "$cxx -O2, -DANIM_SEPARATE_COMPILATION"
# The one-off cost of separate compilation: the implementation unit (what anim::anim_compiled
# compiles), 3 runs.
printf '#define ANIM_IMPLEMENTATION\n#include <anim/anim.hpp>\n' > "$out_dir/implementation_unit.cpp"
for run in 1 2 3; do
    compile implementation -std=c++20 -O2 -DNDEBUG -Isingle_include -c "$out_dir/implementation_unit.cpp" \
        -o "$out_dir/implementation_unit.o"
done
report implementation "$cxx -O2, the implementation unit (ANIM_IMPLEMENTATION, once per program)"

# Separate compilation with the single header precompiled (docs/build_modes.md, "Precompiled
# header"): the header is compiled once into a .gch next to a copy of it, which g++ then
# loads instead of parsing it (it looks for <header>.gch first); the unit's 5 runs alternate
# with 5 more runs without it, and the .gch's own cost (once per target) is reported.
pch_dir="$out_dir/pch"
rm -rf "$pch_dir" "$out_dir"/{pch,tu_separate_again,pch_unit}_{times,cpu}.txt
mkdir -p "$pch_dir/anim"
cp single_include/anim/anim.hpp "$pch_dir/anim/anim.hpp"
compile pch -std=c++20 -O2 -DNDEBUG -DANIM_SEPARATE_COMPILATION -x c++-header "$pch_dir/anim/anim.hpp" \
    -o "$pch_dir/anim/anim.hpp.gch"
for run in 1 2 3 4 5; do
    compile pch_unit -std=c++20 -O2 -DNDEBUG -DANIM_SEPARATE_COMPILATION -I"$pch_dir" -Winvalid-pch -Werror -c "$tu" \
        -o "$out_dir/tu_pch.o"
    compile tu_separate_again "${flags[@]}" -DANIM_SEPARATE_COMPILATION -o "$out_dir/tu_separate.o"
done
report pch "$cxx -O2, precompiling the single header (-DANIM_SEPARATE_COMPILATION, once per target)"
report pch_unit "$cxx -O2, -DANIM_SEPARATE_COMPILATION with the precompiled header"
report tu_separate_again "$cxx -O2, -DANIM_SEPARATE_COMPILATION (alternating with the previous line)"

# What the compiler still generated (deterministic, unlike the times): functions in each
# object file, their bytes, and how many of those bytes are the value variant's machinery
# (std::visit tables, variant special members), the per-value-type code that variant tracks
# keep out of units that do not use it (docs/benchmarks.md, "Compile time").
if command -v nm >/dev/null 2>&1; then
    for object in tu tu_separate implementation_unit; do
        nm -C -S -t d "$out_dir/$object.o" | awk -v name="$object.o" '
            $3 ~ /^[tTwW]$/ { bytes += $2; n++; if ($0 ~ /__variant|std::visit/) variant += $2 }
            END { printf "%s: %d functions, %d bytes of code, %d of them std::variant machinery\n", name, n, bytes, variant }'
    done | tee -a "$report"
fi

# g++'s own account of one header-only compile: its top phases and passes (user + system).
"$cxx" "${flags[@]}" -ftime-report -o "$out_dir/tu_report.o" 2> "$out_dir/tu_time_report.txt"
python3 - "$out_dir/tu_time_report.txt" <<'PY' | tee -a "$report"
import re, sys
rows = []
for line in open(sys.argv[1]):
    m = re.match(r"\s*(.+?)\s*:\s*([\d.]+)\s*\(\s*\d+%\)\s*([\d.]+)\s*\(\s*\d+%\)", line)
    if m:
        rows.append((float(m.group(2)) + float(m.group(3)), m.group(1)))
total = 1.0
for line in open(sys.argv[1]):
    m = re.match(r"\s*TOTAL\s*:\s*([\d.]+)\s+([\d.]+)", line)  # no percentages on this line
    if m:
        total = float(m.group(1)) + float(m.group(2))
print(f"g++ -ftime-report, header-only (one run): {total:.2f} s user + system")
for t, name in sorted((r for r in rows if r[1] != "TOTAL"), reverse=True)[:10]:
    print(f"  {name:36s} {t:6.2f} s  {100 * t / total:5.1f} %")
PY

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
def brief(name):
    # Template arguments beyond the first level are elided: "basic_animation<…>".
    out, depth = [], 0
    for ch in name:
        if ch == "<":
            depth += 1
            out.append(ch if depth == 1 else "…" if depth == 2 else "")
        elif ch == ">":
            out.append(ch if depth == 1 else "")
            depth -= 1
        elif depth <= 1:
            out.append(ch)
    return "".join(out)[:110]
for kind, label in (("InstantiateFunction", "function instantiations"), ("InstantiateClass", "class instantiations"),
                    ("Source", "headers")):
    cost = {}
    for e in events:
        if e.get("name") == kind and e.get("ph") == "X":
            key = brief(e["args"]["detail"])
            cost[key] = cost.get(key, 0) + e["dur"]
    print(f"  top {label} (inclusive, same names summed):")
    for key, dur in sorted(cost.items(), key=lambda kv: -kv[1])[:8]:
        print(f"    {dur / 1e6:5.2f} s  {key}")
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
