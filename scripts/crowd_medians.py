#!/usr/bin/env python3
"""Median figures of several crowd_bench runs, and each variant's ratio to a peer.

Each JSON file is one run of
  crowd_bench --benchmark_repetitions=5 --benchmark_out=<file> --benchmark_out_format=json
The script takes each run's "median" aggregate per cell (variant, characters, threads), then
the median over the runs, and prints ms per frame, ns per joint-instance and the ratio of
every variant's time to the peer's (default: ozz) in the same cell. Standard library only.
See docs/benchmarks.md, "Machine and commands".

usage: scripts/crowd_medians.py run1.json run2.json ... [--peer ozz]
"""

import json
import re
import statistics
import sys
from collections import defaultdict

UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
NAME = re.compile(r"^(?P<variant>[^/]+)/chars:(?P<chars>\d+)/threads:(?P<threads>\d+)")


def run_medians(path):
    """{(variant, chars, threads): (ns per frame, items)} of one run's median aggregates."""
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    cells = {}
    for b in data["benchmarks"]:
        if b.get("error_occurred") or b.get("aggregate_name") != "median":
            continue
        m = NAME.match(b.get("run_name", b["name"]))
        if not m:
            continue
        time = b["real_time"] if "/real_time" in b.get("run_name", b["name"]) else b["cpu_time"]
        cells[(m["variant"], int(m["chars"]), int(m["threads"]))] = (
            time * UNIT_NS[b.get("time_unit", "ns")],
            b.get("items", 1.0),
        )
    return cells


def main(argv):
    peer = "ozz"
    if "--peer" in argv:
        i = argv.index("--peer")
        peer = argv[i + 1]
        del argv[i : i + 2]
    if not argv:
        print(__doc__, file=sys.stderr)
        return 2
    per_cell = defaultdict(list)
    items = {}
    for path in argv:
        for key, (ns, n) in run_medians(path).items():
            per_cell[key].append(ns)
            items[key] = n
    median = {key: statistics.median(v) for key, v in per_cell.items()}
    print(f"{len(argv)} runs; median over the runs of each run's median")
    print(f"{'variant':<14} {'chars':>6} {'thr':>3} {'ms/frame':>9} {'ns/item':>8} {'runs (ms)':<32} to {peer}")
    for key in sorted(median, key=lambda k: (k[1], k[2], k[0])):
        variant, chars, threads = key
        runs = ", ".join(f"{v / 1e6:.2f}" for v in sorted(per_cell[key]))
        peer_time = median.get((peer, chars, threads))
        ratio = f"{median[key] / peer_time:.2f}x" if peer_time and variant != peer else ""
        print(
            f"{variant:<14} {chars:>6} {threads:>3} {median[key] / 1e6:>9.2f} "
            f"{median[key] / items[key]:>8.2f} {runs:<32} {ratio}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
