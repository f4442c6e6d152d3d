#!/usr/bin/python3
"""Hydrostatic tank at the default support ratio: particle pressure against rho0 g (H - y), every solver.

Runs scene.json (0.2 m of water at rest across the dam_break_2d tank, 7.3 mm spacing, support ratio 2) to
t = 2 s with each solver and judges the last 0.2 s (20 frames, pooled, so a solver whose pressure changes
from step to step is judged on its mean): the least-squares slope of particle pressure against height,
against -rho0 g, and the worst layer-averaged pressure (layers one spacing thick), against rho0 g (H - y),
as a fraction of rho0 g H. H is the free surface: the mean height of the top 2% of the particles plus half a
spacing. Prints a markdown table.

    /usr/bin/python3 validation/hydrostatic_tank_2d/pressure_profile.py [--rivulet build/bin/rivulet]
        [--solvers dfsph,iisph,pcisph,pbf,wcsph] [--work out/hydrostatic_tank_2d] [--set KEY=VALUE ...]

--set passes scene values to every run (e.g. --set solver.pressure_gradient=corrected) and names them in the
table's solver column.
"""
import argparse
import glob
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RHO0, G, SPACING, FRAMES = 1000.0, 9.81, 0.0073, 20


def profile(out_dir):
    frames = sorted(glob.glob(os.path.join(out_dir, "frame_*.csv")))[-FRAMES:]
    data = [np.genfromtxt(f, delimiter=",", names=True) for f in frames]
    y = np.concatenate([d["y"] for d in data])
    p = np.concatenate([d["pressure"] for d in data])
    top = np.sort(data[-1]["y"])
    H = top[-max(1, len(top) // 50):].mean() + SPACING / 2
    slope = np.polyfit(y, p, 1)[0] / (-RHO0 * G)
    layer = np.round((y - SPACING / 2) / SPACING).astype(int)
    worst, where = 0.0, 0
    for k in np.unique(layer):
        m = layer == k
        err = (p[m].mean() - RHO0 * G * (H - y[m].mean())) / (RHO0 * G * H)
        if abs(err) > abs(worst):
            worst, where = err, k
    return slope - 1.0, worst, where, H


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rivulet", default="build/bin/rivulet")
    ap.add_argument("--solvers", default="dfsph,iisph,pcisph,pbf,wcsph")
    ap.add_argument("--work", default="out/hydrostatic_tank_2d")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scene value for every run")
    args = ap.parse_args()
    print("| solver | pressure slope vs rho0 g | worst layer vs rho0 g (H - y), of rho0 g H (layer) | H (m) |")
    print("|---|---:|---:|---:|")
    for solver in args.solvers.split(","):
        out = os.path.join(args.work, "_".join([solver] + [kv.replace("=", "-") for kv in args.set]))
        cmd = [args.rivulet, "run", os.path.join(HERE, "scene.json"), "--out", out, "--quiet", "--threads", "2",
               "--set", "solver.name=" + solver]
        for kv in args.set:
            cmd += ["--set", kv]
        label = ", ".join([solver] + ["`" + kv + "`" for kv in args.set])
        if subprocess.run(cmd).returncode != 0:
            print(f"| {label} | run failed | | |")
            continue
        slope, worst, where, H = profile(out)
        print(f"| {label} | {100 * slope:+.2f}% | {100 * worst:+.2f}% (layer {where}) | {H:.4f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
