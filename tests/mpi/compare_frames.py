"""Compares resumed runs' output directories with the uninterrupted run's.

Usage: compare_frames.py UNINTERRUPTED SINGLE RESUMED... (output directories with CSV frames). Each RESUMED
directory must have UNINTERRUPTED's frame files and stats.csv rows at the same times; in its last frame each
column (positions, velocities, density, pressure; rows by particle id) may differ from UNINTERRUPTED's by ten
times the largest difference between UNINTERRUPTED and SINGLE, the same run with another partition (or none),
whose sums differ by round-off alone. Exits 1 naming the directory and column that fail.
"""
import os
import sys

import numpy


def frames(d):
    return sorted(f for f in os.listdir(d) if f.startswith("frame_") and f.endswith(".csv"))


def times(d):
    with open(os.path.join(d, "stats.csv")) as f:
        return [line.split(",")[0] for line in f.read().splitlines()[1:]]


def last_frame(d):
    path = os.path.join(d, frames(d)[-1])
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, numpy.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def main():
    reference, single, *resumed = sys.argv[1:]
    names, ref = last_frame(reference)
    _, one = last_frame(single)
    if one.shape != ref.shape:
        sys.exit(f"FAIL: {single}: last frame {one.shape}, {reference} {ref.shape}")
    yardstick = numpy.abs(one - ref).max(axis=0)
    if not (yardstick[:2] > 0).all():
        sys.exit(f"FAIL: {single} equals {reference} to the bit: no scale of round-off")
    for d in resumed:
        if frames(d) != frames(reference):
            sys.exit(f"FAIL: {d}: frames {frames(d)}, {reference} {frames(reference)}")
        if times(d) != times(reference):
            sys.exit(f"FAIL: {d}: stats.csv times {times(d)}, {reference} {times(reference)}")
        _, mine = last_frame(d)
        if mine.shape != ref.shape:
            sys.exit(f"FAIL: {d}: last frame {mine.shape}, {reference} {ref.shape}")
        diff = numpy.abs(mine - ref).max(axis=0)
        for k, name in enumerate(names):
            print(f"{d}: {name} largest difference {diff[k]:.3g} (two ranks against one process: {yardstick[k]:.3g})")
            if diff[k] > 10.0 * yardstick[k]:
                sys.exit(f"FAIL: {d}: {name} differs by {diff[k]:.3g}, more than ten times {yardstick[k]:.3g}")
    print("OK")


main()
