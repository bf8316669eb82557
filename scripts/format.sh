#!/usr/bin/env bash
# Formats the project's C++ sources with clang-format and the repository's .clang-format, or
# with --check only reports files that differ (what scripts/test.sh runs). The style is pinned
# to clang-format 14 (Debian 12): other versions format some constructs differently, so they
# are refused rather than producing a churn of unrelated changes.
#
#   bash scripts/format.sh          # rewrite files in place
#   bash scripts/format.sh --check  # exit 1 and list the files that are not formatted
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"

mode="${1:-}"
tool="${CLANG_FORMAT:-}"
if [ -z "$tool" ]; then
    for candidate in clang-format-14 clang-format; do
        if command -v "$candidate" >/dev/null 2>&1; then tool="$candidate"; break; fi
    done
fi
if [ -z "$tool" ]; then
    echo "format: clang-format not found (Debian: clang-format)" >&2
    exit 2
fi
if ! "$tool" --version | grep -q "version 14\."; then
    echo "format: $("$tool" --version) is not clang-format 14, the version the style is pinned to" >&2
    exit 2
fi

# The generated single header is excluded: it is rebuilt from the formatted headers.
if git -C "$ANIM_ROOT" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    mapfile -t files < <(git -C "$ANIM_ROOT" ls-files '*.hpp' '*.cpp' | grep -v '^single_include/')
else
    mapfile -t files < <(find include tests examples benchmarks fuzz \( -name '*.hpp' -o -name '*.cpp' \) | sort)
fi

if [ "$mode" = "--check" ]; then
    bad=()
    for f in "${files[@]}"; do
        if ! "$tool" --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
    done
    if [ "${#bad[@]}" -ne 0 ]; then
        echo "format: ${#bad[@]} file(s) differ from .clang-format; run bash scripts/format.sh:" >&2
        printf '  %s\n' "${bad[@]}" >&2
        exit 1
    fi
    echo "format: ${#files[@]} files follow .clang-format"
else
    "$tool" -i "${files[@]}"
    echo "format: formatted ${#files[@]} files"
fi
