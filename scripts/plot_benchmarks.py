#!/usr/bin/env python3
"""SVG plot of the crowd benchmark: ns per joint-instance against the number of characters.

Reads Google Benchmark JSON (crowd_bench --benchmark_out=crowd.json --benchmark_out_format=json)
and writes an SVG with one line per variant and thread count, x on a log scale. Uses the
"median" aggregates when the run had --benchmark_repetitions, else the median of the single
runs. Standard library only. See docs/benchmarks.md.

usage: scripts/plot_benchmarks.py crowd.json docs/crowd_benchmark.svg [--title TEXT]
"""

import json
import math
import re
import statistics
import sys
from collections import defaultdict
from xml.sax.saxutils import escape

UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"]
NAME = re.compile(r"^(?P<variant>[^/]+)/chars:(?P<chars>\d+)/threads:(?P<threads>\d+)")


def ns_per_item(b):
    time = b["real_time"] if "/real_time" in b.get("run_name", b["name"]) else b["cpu_time"]
    return time * UNIT_NS[b.get("time_unit", "ns")] / b.get("items", 1.0)


def load(path):
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    medians, singles = {}, defaultdict(list)
    for b in data["benchmarks"]:
        if b.get("error_occurred"):
            continue
        m = NAME.match(b.get("run_name", b["name"]))
        if not m:
            continue
        key = (m["variant"], int(m["threads"]), int(m["chars"]))
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                medians[key] = ns_per_item(b)
        else:
            singles[key].append(ns_per_item(b))
    points = {k: statistics.median(v) for k, v in singles.items()}
    points.update(medians)
    series = defaultdict(list)
    for (variant, threads, chars), value in points.items():
        series[f"{variant}, {threads} thread{'s' if threads > 1 else ''}"].append((chars, value))
    return {name: sorted(p) for name, p in sorted(series.items())}, data.get("context", {})


def nice_step(span, ticks=6):
    raw = span / ticks
    power = 10 ** math.floor(math.log10(raw))
    for m in (1, 2, 2.5, 5, 10):
        if raw <= m * power:
            return m * power
    return 10 * power


def plot(series, title, subtitle):
    width, height = 760, 460
    left, right, top, bottom = 70, 230, 50, 60
    pw, ph = width - left - right, height - top - bottom
    xs = [x for pts in series.values() for x, _ in pts]
    ys = [y for pts in series.values() for _, y in pts]
    x_lo, x_hi = math.log10(min(xs)), math.log10(max(xs))
    if x_hi == x_lo:
        x_lo, x_hi = x_lo - 0.5, x_hi + 0.5
    step = nice_step(max(ys))
    y_hi = step * math.ceil(max(ys) * 1.05 / step)

    def px(x):
        return left + (math.log10(x) - x_lo) / (x_hi - x_lo) * pw

    def py(y):
        return top + ph - y / y_hi * ph

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{left}" y="22" font-size="15" font-weight="bold">{escape(title)}</text>',
           f'<text x="{left}" y="40" fill="#555">{escape(subtitle)}</text>']
    y = 0.0
    while y <= y_hi + 1e-9:
        out.append(f'<line x1="{left}" y1="{py(y):.1f}" x2="{left + pw}" y2="{py(y):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{left - 6}" y="{py(y) + 4:.1f}" text-anchor="end">{y:g}</text>')
        y += step
    decade = 10 ** math.floor(x_lo)
    while decade <= 10 ** x_hi * 1.0001:
        if decade >= 10 ** x_lo * 0.9999:
            out.append(f'<line x1="{px(decade):.1f}" y1="{top}" x2="{px(decade):.1f}" y2="{top + ph}" stroke="#ddd"/>')
            out.append(f'<text x="{px(decade):.1f}" y="{top + ph + 18}" text-anchor="middle">{decade:,.0f}</text>')
        decade *= 10
    out.append(f'<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="#333"/>')
    out.append(f'<text x="{left + pw / 2}" y="{height - 18}" text-anchor="middle">characters (log scale)</text>')
    out.append(f'<text transform="translate(18 {top + ph / 2}) rotate(-90)" text-anchor="middle">'
               f'ns per joint-instance</text>')
    for i, (name, pts) in enumerate(series.items()):
        colour = COLOURS[i % len(COLOURS)]
        dash = ' stroke-dasharray="6 4"' if "2 threads" in name else ""
        line = " ".join(f"{px(x):.1f},{py(v):.1f}" for x, v in pts)
        out.append(f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="2"{dash}/>')
        for x, v in pts:
            out.append(f'<circle cx="{px(x):.1f}" cy="{py(v):.1f}" r="3" fill="{colour}"/>')
        ly = top + 10 + 20 * i
        out.append(f'<line x1="{left + pw + 15}" y1="{ly}" x2="{left + pw + 45}" y2="{ly}" stroke="{colour}" '
                   f'stroke-width="2"{dash}/>')
        out.append(f'<text x="{left + pw + 52}" y="{ly + 4}">{escape(name)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    title = "Crowd: 67 joints, two clips blended 50/50"
    if "--title" in argv:
        i = argv.index("--title")
        title = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    try:
        series, context = load(argv[1])
    except (OSError, ValueError, KeyError) as e:
        print(f"plot_benchmarks.py: cannot read {argv[1]}: {e}", file=sys.stderr)
        return 1
    if not series:
        print(f"plot_benchmarks.py: {argv[1]} has no crowd benchmark results "
              "(names like variant/chars:N/threads:T)", file=sys.stderr)
        return 1
    subtitle = f"{context.get('num_cpus', '?')} CPUs at {context.get('mhz_per_cpu', '?')} MHz; " \
               f"{context.get('date', '')}; lower is better"
    with open(argv[2], "w", encoding="utf-8") as f:
        f.write(plot(series, title, subtitle))
    print(f"written: {argv[2]} ({len(series)} lines)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
