#!/usr/bin/python3
"""Plots and tabulates the pressure-solver comparison of scripts/compare-solvers.sh.

Reads results.csv (one row per scene and solver) and the stats.csv of every pressure_wave_2d run under
--work, then writes a density-error-against-time plot (PNG) and a Markdown table for docs/solvers.md.
Run with /usr/bin/python3 (Debian's numpy and matplotlib).
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text, fmt):
    try:
        return fmt.format(float(text))
    except (TypeError, ValueError):
        return "n/a"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--work", required=True, help="folder holding <scene>-<solver>/stats.csv")
    ap.add_argument("--results", required=True, help="results.csv of compare-solvers.sh")
    ap.add_argument("--plot", required=True, help="PNG to write")
    ap.add_argument("--table", required=True, help="Markdown table to write")
    args = ap.parse_args()

    rows = read_csv(args.results)
    lines = [
        "| scene | solver | particles | wall s per simulated s | mean dt (s) | iterations/step | "
        "density error avg | density error max | status |",
        "|---|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        if r["status"] != "ok":
            r = dict(r)
            r["wall_per_sim_s"] = None
            r["status"] = "blew up at t = {} s".format(number(r["simulated_s"], "{:.3g}"))
        lines.append(
            "| {} | {} | {} | {} | {} | {} | {}% | {}% | {} |".format(
                r["scene"], r["solver"], r["particles"], number(r["wall_per_sim_s"], "{:.1f}"),
                number(r["mean_dt"], "{:.3g}"), number(r["iterations_per_step"], "{:.1f}"),
                number(r["density_error_avg"], "{:.3f}"), number(r["density_error_max"], "{:.2f}"), r["status"]))
    with open(args.table, "w") as f:
        f.write("\n".join(lines) + "\n")

    panels = [("pressure_wave_2d", "pressure_wave_2d.json (left block 11% denser)"),
              ("pressure_wave_2d_rest", "same, left block at rest density")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for ax, (scene, title) in zip(axes, panels):
        for r in rows:
            if r["scene"] != scene:
                continue
            stats = os.path.join(args.work, scene + "-" + r["solver"], "stats.csv")
            if not os.path.exists(stats):
                continue
            data = read_csv(stats)
            t = [float(d["time"]) for d in data]
            e = [max(1e-4, 100.0 * float(d["density_error_avg"])) for d in data]
            label = r["solver"] if r["status"] == "ok" else r["solver"] + " (blew up)"
            ax.plot(t, e, label=label, linewidth=1.2, marker="x" if r["status"] != "ok" else None)
        ax.set_xlabel("time (s)")
        ax.set_yscale("log")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    axes[0].set_ylabel("average density error max(0, rho/rho0 - 1) (%)")
    fig.tight_layout()
    fig.savefig(args.plot, dpi=110)


if __name__ == "__main__":
    main()
