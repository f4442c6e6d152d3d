"""The 2D dam break of Martin & Moyce (1952) driven from Python through the rivulet module, its surge front
plotted against the experiment (the worked example of docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 validation/python/surge_front.py --out out/surge_front
    # options: --spacing 0.004 (m) --until 0.3 (s) --every 0.01 (s) --solver dfsph --threads 0 (all)

Writes OUT/surge_front.png and OUT/surge_front.csv (T, Z of the simulation). The front and the experiment's
table are read as the validation report reads them (validation/rivulet_output.py,
tests/data/martin_moyce_1952_front.csv): T = t sqrt(2 g / a), Z = x_front / a, a the column's width.
"""
import argparse
import math
import os
import sys

import numpy as np

import rivulet

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.dirname(HERE))
import rivulet_output as ro  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="output directory (created)")
    ap.add_argument("--spacing", type=float, default=0.004, help="particle spacing (m)")
    ap.add_argument("--until", type=float, default=0.3, help="simulated time to reach (s)")
    ap.add_argument("--every", type=float, default=0.01, help="simulated time between front samples (s)")
    ap.add_argument("--solver", default="dfsph", choices=rivulet.solver_names())
    ap.add_argument("--threads", type=int, default=0, help="worker threads (0: every hardware thread)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    sim = rivulet.Simulation("dam_break_2d", overrides={"particle_spacing": args.spacing, "solver.name": args.solver},
                             threads=args.threads)
    scene = sim.scene
    a = scene["fluid_blocks"][0]["max"][0] - scene["fluid_blocks"][0]["min"][0]  # column width (m)
    g = -scene["gravity"][1]
    T, Z = [], []
    k = 0
    while True:
        x = sim.positions.astype(np.float64)
        T.append(sim.time * math.sqrt(2 * g / a))
        Z.append(ro.surge_front(x[:, 0], x[:, 1], args.spacing) / a)
        if sim.arrived(args.until):
            break
        k += 1
        sim.advance_to(min(k * args.every, args.until))
    T, Z = np.array(T), np.array(Z)
    T_exp, Z_exp = ro.read_martin_moyce(os.path.join(ROOT, "tests", "data", "martin_moyce_1952_front.csv"))

    np.savetxt(os.path.join(args.out, "surge_front.csv"), np.column_stack([T, Z]), delimiter=",", header="T,Z",
               comments="", fmt="%.6g")
    # Martin & Moyce's points from T = 0.8 to where the run ends (or to Z = 4, the tank's far wall, at T ~ 3).
    T_hi = min(3.0, T[-1])
    points = np.count_nonzero((T_exp >= 0.8) & (T_exp <= T_hi))
    shift = None
    line = "%s, %d particles, %d steps to t = %.3g s" % (args.solver, sim.fluid_count, sim.step_count, sim.time)
    if points:
        shift, worst, _ = ro.best_time_shift(T, Z, T_exp, Z_exp, T_range=(0.8, T_hi))
        line += "; front within %.1f%% of Martin & Moyce at %d points (T 0.8 to %.2f, release shifted by %+.3f)" % (
            100 * worst, points, T_hi, shift)
    print(line)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(T, Z, "-", color="tab:blue", label="rivulet %s, spacing %g mm" % (args.solver, 1000 * args.spacing))
    if shift:
        ax.plot(T - shift, Z, "--", color="tab:blue", alpha=0.6,
                label="the same, release shifted by dT = %+.3f" % shift)
    ax.plot(T_exp, Z_exp, "o", color="black", markerfacecolor="none", label="Martin & Moyce (1952)")
    ax.axhline(4.0, color="grey", linewidth=0.8, linestyle=":")
    ax.set_xlabel("T = t sqrt(2g/a)")
    ax.set_ylabel("Z = x_front / a")
    ax.set_title("2D dam break: surge front")
    ax.set_xlim(0, max(T[-1], 0.5))
    ax.set_ylim(0.8, 4.4)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left")
    fig.tight_layout()
    png = os.path.join(args.out, "surge_front.png")
    fig.savefig(png, dpi=110)
    print("wrote " + png)


if __name__ == "__main__":
    main()
