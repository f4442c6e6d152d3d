#!/usr/bin/python3
"""Hydrostatic tank at the default support ratio: particle pressure against rho0 g (H - y), every solver.

Runs scene.json (0.2 m of water at rest across the dam_break_2d tank, 7.3 mm spacing, support ratio 2) to
t = 2 s with each solver and judges the last 0.2 s (20 frames, pooled, so a solver whose pressure changes
from step to step is judged on its mean): the least-squares slope of particle pressure against height,
against -rho0 g, and the worst layer-averaged pressure (layers one spacing thick), against rho0 g (H - y),
as a fraction of rho0 g H. H is the free surface: the mean height of the top 2% of the particles plus half a
spacing. Each solver runs --variants times with gravity scaled by 1, 1 + 1e-6, 1 - 1e-6, 1 + 2e-6, ... (a
change at round-off that draws another settled arrangement); the table judges their frames pooled and gives
the range of the single runs' worst layers beside it. Prints a markdown table.

    /usr/bin/python3 validation/hydrostatic_tank_2d/pressure_profile.py [--rivulet build/bin/rivulet]
        [--solvers dfsph,iisph,pcisph,pbf,wcsph] [--variants 5] [--work out/hydrostatic_tank_2d]
        [--set KEY=VALUE ...]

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


def load(out_dir):
    """Heights, pressures (the last FRAMES frames together) and the free surface H of one run."""
    frames = sorted(glob.glob(os.path.join(out_dir, "frame_*.csv")))[-FRAMES:]
    data = [np.genfromtxt(f, delimiter=",", names=True) for f in frames]
    top = np.sort(data[-1]["y"])
    H = top[-max(1, len(top) // 50):].mean() + SPACING / 2
    return np.concatenate([d["y"] for d in data]), np.concatenate([d["pressure"] for d in data]), H


def profile(runs):
    """Slope error, worst layer error, its layer and H of the runs' frames pooled (runs: load()'s results)."""
    y = np.concatenate([r[0] for r in runs])
    p = np.concatenate([r[1] for r in runs])
    H = float(np.mean([r[2] for r in runs]))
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
    ap.add_argument("--variants", type=int, default=5, help="runs per solver, gravity scaled by 1, 1 +- 1e-6, ...")
    ap.add_argument("--work", default="out/hydrostatic_tank_2d")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scene value for every run")
    args = ap.parse_args()
    scales = [1.0]
    for k in range(1, args.variants):
        scales.append(1.0 + (1 if k % 2 else -1) * 1e-6 * ((k + 1) // 2))
    print("| solver | pressure slope vs rho0 g | worst layer vs rho0 g (H - y), of rho0 g H (layer) | single runs' worst layer | H (m) |")
    print("|---|---:|---:|---:|---:|")
    for solver in args.solvers.split(","):
        label = ", ".join([solver] + ["`" + kv + "`" for kv in args.set])
        outs = []
        for scale in scales:
            name = "_".join([solver] + [kv.replace("=", "-") for kv in args.set] + [f"g{scale:.6f}"])
            out = os.path.join(args.work, name)
            cmd = [args.rivulet, "run", os.path.join(HERE, "scene.json"), "--out", out, "--quiet", "--threads", "2",
                   "--set", "solver.name=" + solver, "--set", f"gravity=[0,{-G * scale:.9f}]"]
            for kv in args.set:
                cmd += ["--set", kv]
            if subprocess.run(cmd).returncode != 0:
                break
            outs.append(out)
        if len(outs) != len(scales):
            print(f"| {label} | run failed | | | |")
            continue
        runs = [load(o) for o in outs]
        slope, worst, where, H = profile(runs)
        singles = [profile([r])[1] for r in runs]
        print(f"| {label} | {100 * slope:+.2f}% | {100 * worst:+.2f}% (layer {where}) | "
              f"{100 * min(singles, key=abs):+.2f} to {100 * max(singles, key=abs):+.2f}% | {H:.4f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
