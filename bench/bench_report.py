#!/usr/bin/python3
"""Rewrites the generated sections of docs/benchmarks.md and draws docs/images/ns_per_particle_step.png
from the JSON lines written by scripts/bench.sh (one `rivulet bench --json` object per run, with the
series, label and repeat added).

Generated sections sit between `<!-- bench:NAME -->` and `<!-- /bench:NAME -->`; the prose around them
is kept. Run by scripts/bench.sh with Debian's /usr/bin/python3 (numpy, matplotlib):

    /usr/bin/python3 bench/bench_report.py --results build/bench/results.jsonl --docs docs --root .
"""
import argparse
import datetime
import json
import os
import re
import statistics
import subprocess
import sys

# SPlisHSPlasH 2.16 on this kind of machine (issue 5): 3D dam break, 6,859 fluid particles, DFSPH with
# 0.05% density and 0.1% divergence tolerance, mean dt 4.1 ms.
SPH_REF = {
    "particles": 6859,
    "ms_per_step": {1: 12.5, 2: 8.8},
    "density_iterations": 3.8,
    "divergence_iterations": 1.5,
    "dt_ms": 4.1,
}


def sh(cmd, cwd=None):
    try:
        return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return ""


def machine():
    info = {}
    for line in sh(["lscpu"]).splitlines():
        if ":" in line:
            k, v = line.split(":", 1)
            info[k.strip()] = v.strip()
    model = info.get("Model name", "unknown CPU")
    cpus = info.get("CPU(s)", "?")
    flags = info.get("Flags", "").split()
    simd = ", ".join(f for f in ("sse4_2", "avx", "avx2", "fma", "avx512f") if f in flags)
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            mem = ", %.0f GiB memory" % (kb / 2**20)
    except (OSError, ValueError, IndexError):
        pass
    return "%s, %s CPUs%s (%s)" % (model, cpus, mem, simd or "no AVX")


def load(path):
    rows = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line:
                rows.append(json.loads(line))
    return rows


def group(rows, series):
    """{(label, threads): [runs]} for one series."""
    out = {}
    for r in rows:
        if r.get("series") == series:
            out.setdefault((int(r["label"]), int(r["threads"])), []).append(r)
    return out


def med(runs, key):
    return statistics.median(r[key] for r in runs)


def spread(runs, key):
    vals = [r[key] for r in runs]
    return min(vals), max(vals)


def fmt_ns(runs):
    lo, hi = spread(runs, "ns_per_particle_step")
    return "%.0f (%.0f-%.0f)" % (med(runs, "ns_per_particle_step"), lo, hi)


def spacing_of(runs):
    m = re.search(r"particle_spacing=([0-9.eE+-]+)", runs[0].get("args", ""))
    return float(m.group(1)) if m else float("nan")


def two_thread_series(rows, series):
    """[(label, runs)] of a size series' 2-thread runs by label, and the smallest size's median ns."""
    g = group(rows, series)
    two = sorted((k[0], v) for k, v in g.items() if k[1] == 2)
    return two, (med(two[0][1], "ns_per_particle_step") if two else None)


def table_scaling(rows):
    two, base = two_thread_series(rows, "threads3d")
    if not two:
        return "(no scaling runs)"
    out = ["| target | fluid particles | spacing (m) | runs | ns/particle-step, median (min-max) | M particle-steps/s | ratio to smallest | bytes/particle |",
           "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for label, runs in two:
        ns = med(runs, "ns_per_particle_step")
        out.append("| %s | %d | %.4g | %d | %s | %.3f | %.2f | %.0f |" % (
            "{:,}".format(label), runs[0]["particles"], spacing_of(runs), len(runs), fmt_ns(runs),
            med(runs, "particle_steps_per_second") / 1e6, ns / base, runs[0]["memory_bytes"] / runs[0]["particles"]))
    worst = max(med(r, "ns_per_particle_step") for _, r in two) / min(med(r, "ns_per_particle_step") for _, r in two)
    out.append("")
    out.append("Largest / smallest ns per particle-step over the series: **%.2f** (goal: at most 1.3)." % worst)
    return "\n".join(out)


def table_threads(rows, series, what):
    g = group(rows, series)
    labels = sorted({k[0] for k in g})
    out = ["| %s target | fluid particles | 1 thread ns/particle-step | 2 threads ns/particle-step | speed-up 2 vs 1 |" % what,
           "| ---: | ---: | ---: | ---: | ---: |"]
    for label in labels:
        one, two = g.get((label, 1)), g.get((label, 2))
        if not one or not two:
            continue
        out.append("| %s | %d | %s | %s | %.2f |" % ("{:,}".format(label), one[0]["particles"], fmt_ns(one), fmt_ns(two),
                                                     med(one, "ns_per_particle_step") / med(two, "ns_per_particle_step")))
    return "\n".join(out)


def table_dfsph(rows):
    out = ["| build | threads | fluid particles | ms/step, median | mean dt (ms) | density + divergence iterations/step | M particle-steps/s | SPlisHSPlasH ms/step | SPlisHSPlasH M particle-steps/s | ratio (ours / theirs) | ratio per simulated second |",
           "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    cases = [(build, item) for series, build in (("dfsph", "portable (SSE2)"), ("dfsph_native", "`-march=native` (AVX2 + FMA)"))
             for item in sorted(group(rows, series).items(), key=lambda kv: kv[0][1])]
    for build, ((label, t), runs) in cases:
        ref_ms = SPH_REF["ms_per_step"].get(t)
        if ref_ms is None:
            continue
        ours = med(runs, "particle_steps_per_second") / 1e6
        theirs = SPH_REF["particles"] / (ref_ms * 1e-3) / 1e6
        ms = med(runs, "ms_per_step")
        dt = med(runs, "dt_avg") * 1e3
        # Wall time per simulated second: ms/step / dt, theirs 8.8 ms / 4.1 ms.
        per_sim = (ref_ms / SPH_REF["dt_ms"]) / (ms / dt) if dt > 0 else float("nan")
        out.append("| %s | %d | %d | %.2f | %.2f | %.1f + %.1f | %.3f | %.1f | %.3f | **%.2f** | %.2f |" % (
            build, t, runs[0]["particles"], ms, dt, med(runs, "pressure_iterations_avg"), med(runs, "divergence_iterations_avg"),
            ours, ref_ms, theirs, ours / theirs, per_sim))
    return "\n".join(out)


def table_dfsph_sizes(rows):
    two, base = two_thread_series(rows, "dfsph_sizes")
    if not two:
        return "(no DFSPH size runs)"
    out = ["| target | fluid particles | spacing (m) | runs | steps timed from t (s) | ns/particle-step, median (min-max) | density + divergence iterations/step | ratio to smallest | bytes/particle |",
           "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for label, runs in two:
        out.append("| %s | %d | %.4g | %d | %d from %.3f | %s | %.1f + %.1f | %.2f | %.0f |" % (
            "{:,}".format(label), runs[0]["particles"], spacing_of(runs), len(runs), runs[0]["steps"],
            runs[0].get("time_start", 0.0), fmt_ns(runs),
            med(runs, "pressure_iterations_avg"), med(runs, "divergence_iterations_avg"),
            med(runs, "ns_per_particle_step") / base, runs[0]["memory_bytes"] / runs[0]["particles"]))
    return "\n".join(out)


def table_memory(rows):
    out = ["| case | solver | fluid particles | boundary particles | memory_bytes | bytes per fluid particle |",
           "| --- | --- | ---: | ---: | ---: | ---: |"]
    seen = set()
    for r in rows:
        if r.get("series") not in ("threads3d", "threads2d", "dfsph", "memory"):  # dfsph_native: the same bytes
            continue
        recomputed = "solver.cache_gradients=false" in r.get("args", "")
        key = (r["series"], r["label"], recomputed)
        if key in seen:
            continue
        seen.add(key)
        solver = r["solver"] + (" (`solver.cache_gradients=false`)" if recomputed else "")
        out.append("| %dD dam break ~%s | %s | %d | %d | %s | %.0f |" % (
            r["dimension"], "{:,}".format(int(r["label"])), solver, r["particles"], r["boundary_particles"],
            "{:,}".format(r["memory_bytes"]), r["memory_bytes"] / r["particles"]))
    return "\n".join(out)


def table_callgrind(rows):
    out = ["| scene | solver | fluid particles | counted steps | instructions | instructions per particle-step |",
           "| --- | --- | ---: | ---: | ---: | ---: |"]
    for r in rows:
        if r.get("series") != "callgrind":
            continue
        n = r["particles"] * r["counted_steps"]
        out.append("| dam_break_3d, particle_spacing=0.0097 | %s | %d | %d | %s | %.0f |" % (
            r["label"], r["particles"], r["counted_steps"], "{:,}".format(r["instructions"]), r["instructions"] / n))
    return "\n".join(out)


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for series, dim in (("threads3d", "3D"), ("threads2d", "2D")):
        g = group(rows, series)
        for t, style in ((2, "o-"), (1, "s--")):
            pts = sorted((v[0]["particles"], med(v, "ns_per_particle_step"), *spread(v, "ns_per_particle_step"))
                         for k, v in g.items() if k[1] == t)
            if not pts:
                continue
            n = [p[0] for p in pts]
            y = [p[1] for p in pts]
            err = [[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]]
            ax.errorbar(n, y, yerr=err, fmt=style, capsize=3, label="%s dam break, WCSPH, %d thread%s" % (dim, t, "s" if t > 1 else ""))
    # DFSPH's size series (2 threads, timed from t = 0.1 s): its cost per particle-step includes the
    # pressure solve's iterations, which grow with the column's depth in particles.
    two, _ = two_thread_series(rows, "dfsph_sizes")
    if two:
        pts = sorted((runs[0]["particles"], med(runs, "ns_per_particle_step"), *spread(runs, "ns_per_particle_step"))
                     for _, runs in two)
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts],
                    yerr=[[p[1] - p[2] for p in pts], [p[3] - p[1] for p in pts]], fmt="^-", capsize=3,
                    label="3D dam break, DFSPH 0.05%, 2 threads, from t = 0.1 s")
    ax.set_xscale("log")
    ax.set_ylim(0, ax.get_ylim()[1] * 1.35)  # room above the curves for the legend
    ax.set_xlabel("fluid particles")
    ax.set_ylabel("wall time per particle-step (ns)")
    ax.set_title("Rivulet native: ns per particle-step (median, bars: min-max)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def replace_section(text, name, body):
    begin, end = "<!-- bench:%s -->" % name, "<!-- /bench:%s -->" % name
    block = "%s\n%s\n%s" % (begin, body, end)
    pat = re.compile(re.escape(begin) + ".*?" + re.escape(end), re.S)
    if pat.search(text):
        return pat.sub(lambda _: block, text)
    return text.rstrip("\n") + "\n\n" + block + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True)
    ap.add_argument("--docs", required=True)
    ap.add_argument("--root", default=".")
    args = ap.parse_args()
    rows = load(args.results)
    if not rows:
        print("bench_report: no results in %s" % args.results, file=sys.stderr)
        return 1
    md = os.path.join(args.docs, "benchmarks.md")
    text = open(md).read() if os.path.exists(md) else "# Benchmarks\n"
    commit = sh(["git", "rev-parse", "--short", "HEAD"], cwd=args.root) or "unknown"
    dirty = " (with uncommitted changes)" if sh(["git", "status", "--porcelain", "--untracked-files=no", "src"], cwd=args.root) else ""
    repeats = max((r.get("repeat", 1) for r in rows), default=1)
    meta = "\n".join([
        "- Date: %s" % datetime.datetime.now().strftime("%Y-%m-%d %H:%M %Z").strip(),
        "- Commit: `%s`%s" % (commit, dirty),
        "- Machine: %s" % machine(),
        "- Command: `make bench` (= `bash scripts/bench.sh` after the build), %d runs per configuration; tables give the median and (min-max) of the runs" % repeats,
    ])
    sections = {
        "meta": meta,
        "scaling": table_scaling(rows),
        "threads3d": table_threads(rows, "threads3d", "3D"),
        "threads2d": table_threads(rows, "threads2d", "2D"),
        "dfsph": table_dfsph(rows),
        "dfsph_sizes": table_dfsph_sizes(rows),
        "memory": table_memory(rows),
        "callgrind": table_callgrind(rows),
    }
    web = os.path.join(args.docs, "benchmarks-web.md")
    if os.path.exists(web):
        # The browser figures live in docs/benchmarks-web.md (written by web/tools/bench-web.mjs); a copy
        # is kept here so that docs/benchmarks.md holds every speed figure.
        body = open(web).read().strip()
        sections["web"] = ("_Copied from [benchmarks-web.md](benchmarks-web.md) by bench/bench_report.py; "
                           "regenerate that file with `node web/tools/bench-web.mjs`._\n\n" + body)
    for name, body in sections.items():
        text = replace_section(text, name, body)
    with open(md, "w") as f:
        f.write(text)
    img_dir = os.path.join(args.docs, "images")
    os.makedirs(img_dir, exist_ok=True)
    plot(rows, os.path.join(img_dir, "ns_per_particle_step.png"))
    print("bench_report: wrote %s and %s" % (md, os.path.join(img_dir, "ns_per_particle_step.png")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
