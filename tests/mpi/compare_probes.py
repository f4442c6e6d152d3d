"""Compares a distributed run's probes.csv with the run in one process.

Usage: compare_probes.py RANKS SINGLE STRONGER WEAKER (probes.csv files; STRONGER and WEAKER are the single
run with gravity one float32 ulp stronger and weaker). The header and the time column must be the same; each
probe's largest difference from SINGLE may be ten times the larger of the one-ulp runs' (the ranks' states
differ from the single run's by round-off of that scale, docs/scaling.md). Exits 1 with the column and row
that fail.
"""
import sys


def read(path):
    with open(path) as f:
        lines = f.read().splitlines()
    return lines[0], [[float(v) for v in line.split(",")] for line in lines[1:]]


def main():
    ranks_path, single_path, stronger_path, weaker_path = sys.argv[1:5]
    header, ranks = read(ranks_path)
    single_header, single = read(single_path)
    ulps = [read(stronger_path)[1], read(weaker_path)[1]]
    if header != single_header:
        sys.exit(f"FAIL: header {header!r}, one process {single_header!r}")
    if len(ranks) != len(single) or any(len(u) != len(single) for u in ulps):
        sys.exit(f"FAIL: {len(ranks)} rows, one process {len(single)}")
    if len(single) < 2:
        sys.exit("FAIL: fewer than two rows")
    names = header.split(",")
    for row_r, row_s in zip(ranks, single):
        if row_r[0] != row_s[0]:
            sys.exit(f"FAIL: a row at t = {row_r[0]}, one process t = {row_s[0]}")
    for k in range(1, len(names)):
        diff = max(abs(a[k] - b[k]) for a, b in zip(ranks, single))
        yardstick = max(abs(u[i][k] - single[i][k]) for u in ulps for i in range(len(single)))
        largest = max(abs(b[k]) for b in single)
        print(f"{names[k]}: largest difference {diff:.3g}, one ulp of g {yardstick:.3g}, largest reading {largest:.4g}")
        if largest == 0.0:
            sys.exit(f"FAIL: {names[k]} reads 0 throughout")
        if diff > 10.0 * yardstick:
            sys.exit(f"FAIL: {names[k]} differs by {diff:.3g}, more than ten times one ulp of g ({yardstick:.3g})")
    print("OK")


main()
