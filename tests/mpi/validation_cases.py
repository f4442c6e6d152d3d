#!/usr/bin/python3
"""Two validation cases of the test suite run through the command line under mpirun (or in one process) and
judged by the criteria of their GoogleTest cases, against the experiment and the physics, not against another run:

    dam_break_2d  tests/test_validation_dam_break.cpp: the Martin & Moyce (1952) surge front, a/40, WCSPH
    dam_break_3d  tests/test_validation_dam_break_3d.cpp: the 3D column at a/10, no leak, no explosion,
                  no energy gain

    /usr/bin/python3 tests/mpi/validation_cases.py --rivulet build/bin/rivulet --work build/tests/mpi_validation \\
        --mpirun "mpirun --allow-run-as-root --oversubscribe" --np 2 --case dam_break_2d

The run writes gathered CSV frames (rank 0, rows by particle id) and stats.csv; the front and the experiment's
table are read as the validation report reads them (validation/rivulet_output.py). Exit code 0 when every
criterion holds, 1 otherwise. Needs Debian's /usr/bin/python3 with numpy.
"""
import argparse
import math
import os
import shlex
import shutil
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "validation"))
import rivulet_output as ro  # noqa: E402

G = 9.81
A = 0.146  # the Martin & Moyce column's width (m)
V_FALL = math.sqrt(2.0 * G * 2.0 * A)  # free fall from the column top (m/s)

# Each case: its scene and the overrides that make it the GoogleTest case's definition (rivulet_validation::
# dam_break_2d / dam_break_3d with c0 = 30 m/s and artificial viscosity alpha = 0.02), the simulated time and
# the output interval (the tests sample every 4 and 5 steps, 0.2 and 0.5 ms; here every frame).
CASES = {
    "dam_break_2d": {
        "scene": "scenes/dam_break_2d.json",
        "set": ["particle_spacing=%.17g" % (A / 40), "domain.max=[0.584,0.4]", "fluid.eos.speed_of_sound=30",
                "fluid.viscosity.model=artificial", "fluid.viscosity.alpha=0.02"],
        # T = t sqrt(2 g / a) up to the largest shifted instant compared, 3.0 + 0.2, plus a margin of 0.05
        "until": 3.25 / math.sqrt(2.0 * G / A),
        "every": 0.002,
    },
    "dam_break_3d": {
        "scene": "scenes/dam_break_3d.json",
        "set": ["particle_spacing=%.17g" % (A / 10), "domain.max=[0.584,0.35,0.146]", "fluid.eos.speed_of_sound=30",
                "fluid.viscosity.model=artificial", "fluid.viscosity.alpha=0.02"],
        "until": 0.6,
        "every": 0.004,
    },
}


def run(args, case):
    out = os.path.join(args.work, "%s_%s_np%d" % (args.case, args.solver, args.np))
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    cmd = [args.rivulet, "run", os.path.join(ROOT, case["scene"]), "--out", out, "--format", "csv",
           "--until", "%.17g" % case["until"], "--every", "%g" % case["every"], "--threads", str(args.threads),
           "--quiet", "--set", "solver.name=" + args.solver]
    for s in case["set"]:
        cmd += ["--set", s]
    if args.np > 1:
        cmd = shlex.split(args.mpirun) + ["-np", str(args.np)] + cmd
    print("run: " + " ".join(cmd), flush=True)
    r = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(r.stdout)
    sys.stderr.write(r.stderr)
    if r.returncode != 0:
        print("FAIL: the run exited with %d" % r.returncode)
        sys.exit(1)
    frames = ro.frame_paths(out)
    stats = ro.read_stats(out)
    if len(frames) != len(stats["time"]):
        print("FAIL: %d frames for %d rows of stats.csv" % (len(frames), len(stats["time"])))
        sys.exit(1)
    return frames, stats


def check(failures, ok, what):
    print("%s: %s" % ("pass" if ok else "FAIL", what))
    if not ok:
        failures.append(what)


def dam_break_2d(frames, stats, spacing):
    """tests/test_validation_dam_break.cpp: the front at t = 0 at x = a; with the best global time shift
    |dT| <= 0.2 the front within 10% of Martin & Moyce for T in [0.8, 3.0]."""
    scale = math.sqrt(2.0 * G / A)
    T_sim = stats["time"] * scale
    Z_sim = np.array([ro.surge_front(f["x"], f["y"], spacing) / A for f in map(ro.read_frame, frames)])
    T_exp, Z_exp = ro.read_martin_moyce(os.path.join(ROOT, "tests", "data", "martin_moyce_1952_front.csv"))
    dT, worst, err = ro.best_time_shift(T_sim, Z_sim, T_exp, Z_exp)
    sel = (T_exp >= 0.8) & (T_exp <= 3.0)
    for Te, Ze, e in zip(T_exp[sel], Z_exp[sel], err):
        print("T = %.2f: Z_exp = %.2f, Z_sph = %.3f (%+.1f%%)" % (Te, Ze, Ze * (1 + e), 100 * e))
    failures = []
    check(failures, abs(Z_sim[0] - 1.0) <= 1e-4, "front at t = 0 at Z = %.5f (the column's edge, Z = 1)" % Z_sim[0])
    # 10%, the GoogleTest case's band: a/40 resolves the front to 2.5% of Z = 1; the rest covers the
    # experiment's run-to-run scatter and the free-slip floor.
    check(failures, worst <= 0.10, "surge front within %.1f%% of Martin & Moyce (limit 10%%), shift dT = %+.3f"
          % (100 * worst, dT))
    return failures


def dam_break_3d(frames, stats, spacing, domain_min, domain_max):
    """tests/test_validation_dam_break_3d.cpp: 2000 particles; no particle centre past the first wall layer; the
    99th speed percentile at most 2 and the largest speed at most 4 times the free fall from the column top; the
    average compression at most 3%; no energy gain beyond 1% of E0; the front past 3.5 a."""
    half = 0.5 * spacing
    lo, hi = np.array(domain_min) - half, np.array(domain_max) + half
    leaked = v99 = x_max = 0.0
    for f in map(ro.read_frame, frames):
        x = np.stack([f["x"], f["y"], f["z"]], axis=1)
        inside = np.all((x >= lo) & (x <= hi), axis=1)  # NaN fails both tests
        leaked = max(leaked, int(np.count_nonzero(~inside)))
        s = np.sort(np.sqrt(f["vx"] ** 2 + f["vy"] ** 2 + f["vz"] ** 2))
        v99 = max(v99, float(s[min(len(s) - 1, int(0.99 * len(s)))]))  # as speed_quantile(sim, 0.99)
        x_max = max(x_max, float(np.max(f["x"])))
    E = stats["kinetic_energy"] + stats["potential_energy"]
    E0 = E[0]
    failures = []
    check(failures, int(stats["particles"][0]) == 2000, "%d fluid particles (10 x 20 x 10)" % stats["particles"][0])
    check(failures, leaked == 0, "%d particles leaked past the first wall layer (none may)" % leaked)
    check(failures, v99 <= 2.0 * V_FALL, "99th speed percentile %.2f m/s <= 2 x free fall %.2f m/s" % (v99, V_FALL))
    check(failures, float(np.max(stats["max_speed"])) <= 4.0 * V_FALL,
          "largest speed %.2f m/s <= 4 x free fall" % np.max(stats["max_speed"]))
    check(failures, float(np.max(stats["density_error_avg"])) <= 0.03,
          "largest average compression %.2f%% <= 3%%" % (100 * np.max(stats["density_error_avg"])))
    check(failures, np.max(E) - E0 <= 0.01 * E0, "energy at most %+.3f%% of E0 (limit +1%%)" % (100 * (np.max(E) - E0) / E0))
    check(failures, x_max > 3.5 * A, "front reached x = %.3f m (past 3.5 a = %.3f m)" % (x_max, 3.5 * A))
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rivulet", required=True, help="the rivulet binary")
    ap.add_argument("--work", required=True, help="folder for the runs (each case's run is made afresh)")
    ap.add_argument("--case", required=True, choices=sorted(CASES))
    ap.add_argument("--mpirun", default="mpirun", help="the launcher and its options (used with --np > 1)")
    ap.add_argument("--np", type=int, default=2, help="ranks (1: one process, without the launcher)")
    ap.add_argument("--solver", default="wcsph", help="solver.name (the GoogleTest cases use wcsph)")
    ap.add_argument("--threads", type=int, default=1, help="threads per rank")
    args = ap.parse_args()
    case = CASES[args.case]
    frames, stats = run(args, case)
    if args.case == "dam_break_2d":
        failures = dam_break_2d(frames, stats, A / 40)
    else:
        failures = dam_break_3d(frames, stats, A / 10, (0.0, 0.0, 0.0), (0.584, 0.35, 0.146))
    print("%s on %d rank(s), %s: %d steps to t = %.4g s; %s" % (args.case, args.np, args.solver, int(stats["step"][-1]),
                                                            stats["time"][-1], "FAILED" if failures else "passed"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
