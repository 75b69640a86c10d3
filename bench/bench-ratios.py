#!/usr/bin/env python3
"""Ratio table of `rayme bench` against embree_raw, from outputs collected in alternating rounds.

Usage: bench-ratios.py RAW_1.txt JSON_1.json [RAW_2.txt JSON_2.json ...]
For every ray kind, thread count and mode it takes the median Mrays/s over the rounds of each side
and prints rayme / embree_raw (above 1.0: rayme faster).
"""
import json
import re
import statistics
import sys

RAW_LINE = re.compile(r"bvh default (\w+)\s*\((rtc\w+)[^)]*\)\s+threads=(\d+) rays=\d+ : median ([\d.]+) Mrays/s")


def raw_rates(path):
    out = {}
    for line in open(path):
        m = RAW_LINE.search(line)
        if m:
            kind, call, threads, rate = m.groups()
            mode = "batch16" if call.endswith("16") else "single"
            out[(kind, mode, int(threads))] = float(rate)
    return out


def rayme_rates(path, backend):
    report = json.load(open(path))
    return {(m["kind"], m["mode"], m["threads"]): m["mrays_per_s"] for m in report["measurements"] if m["backend"] == backend}


def main(args):
    if len(args) < 2 or len(args) % 2:
        sys.exit(__doc__)
    raws = [raw_rates(p) for p in args[0::2]]
    reports = args[1::2]
    backends = sorted({m["backend"] for p in reports for m in json.load(open(p))["measurements"]})
    keys = sorted(raws[0], key=lambda k: (k[1], k[0], k[2]))
    print(f"{'rays':<10} {'mode':<8} {'threads':>7} {'embree_raw':>11}", *(f"{b + ' Mrays/s':>16} {'ratio':>6}" for b in backends))
    for key in keys:
        raw = statistics.median(r[key] for r in raws if key in r)
        cells = []
        for b in backends:
            vals = [rayme_rates(p, b).get(key) for p in reports]
            vals = [v for v in vals if v is not None]
            med = statistics.median(vals) if vals else float("nan")
            cells.append(f"{med:>16.2f} {med / raw:>6.2f}")
        print(f"{key[0]:<10} {key[1]:<8} {key[2]:>7} {raw:>11.2f}", *cells)


if __name__ == "__main__":
    main(sys.argv[1:])
