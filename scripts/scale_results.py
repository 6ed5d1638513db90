#!/usr/bin/env python3
"""Measures how planning scales with the swarm (docs/results.md, "Large swarms").

Usage: scripts/scale_results.py [--bin build/bin] [--seeds 10] [--out out/scale]
                                [--scenario NAME ...] [--threads 2]

For every scenario: `apiary plan --seed k` for k = 1..seeds (in process, --threads), each
plan's certificate, T, worst terminal error, closest pair and wall time; and `apiary bench`
for the time per evaluation of the batch kernel and the scalar reference. Writes
OUT/scale.json (every run) and OUT/scale.png (cost per evaluation and wall time per plan
against N, log-log, with the fitted power laws), and prints a Markdown table.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

DEFAULT = ["paper_v5", "triangle7", "grid20", "grid20_wedge", "wedge20_grid", "grid50_wedge",
           "wedge50_grid"]


def fit_power(ns, ys):
    """y = a N^b by least squares on logs; returns (a, b)."""
    lx = [math.log(n) for n in ns]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((x - mx) ** 2 for x in lx)
    b = sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sxx if sxx > 0 else 0.0
    return math.exp(my - b * mx), b


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--config", default="config/scenarios")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="out/scale")
    ap.add_argument("--scenario", nargs="*", default=DEFAULT)
    ap.add_argument("--bench-time", type=float, default=1.0)
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw OUT/scale.png and the table from an earlier OUT/scale.json")
    a = ap.parse_args()
    if a.seeds < 1:
        sys.exit(f"--seeds = {a.seeds}: must be >= 1")
    os.makedirs(a.out, exist_ok=True)
    apiary = os.path.join(a.bin, "apiary")
    files = [os.path.join(a.config, s + ".yaml") for s in a.scenario]
    for f in files:
        if not os.path.isfile(f):
            sys.exit(f"--scenario: no file {f}")

    if a.plot_only:
        with open(os.path.join(a.out, "scale.json")) as f:
            results = json.load(f)
        report(a, results)
        return
    bench_json = os.path.join(a.out, "bench.json")
    subprocess.run([apiary, "bench", "--skip-runs", "--min-time", str(a.bench_time),
                    "--candidates", "256", "--json", bench_json, "--scenario", *files],
                   check=True, stdout=subprocess.DEVNULL)
    with open(bench_json) as f:
        bench = json.load(f)

    results = {"bench": bench, "threads": a.threads, "runs": []}
    for name, f in zip(a.scenario, files):
        for seed in range(1, a.seeds + 1):
            plan = os.path.join(a.out, f"{name}-{seed}.json")
            t0 = time.monotonic()
            p = subprocess.run([apiary, "plan", "--scenario", f, "--seed", str(seed), "--threads",
                                str(a.threads), "--progress", "never", "-o", plan],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            wall = time.monotonic() - t0
            if p.returncode != 0:
                sys.exit(f"apiary plan {name} seed {seed} failed:\n{p.stdout}")
            with open(plan) as g:
                doc = json.load(g)
            c = doc["certificate"]
            run = {"scenario": name, "uavs": len(doc["uavs"]),
                   "seed": seed, "wall_s": wall, "passed": c["passed"],
                   "T_s": c["objective"]["T"], "max_terminal_error_m": c["max_terminal_error_m"],
                   "min_pair_m": c["min_pair_distance_m"], "max_pair_m": c["max_pair_distance_m"],
                   "constructed": doc.get("construction") is not None}
            results["runs"].append(run)
            print(f"{name} seed {seed}: {'passed' if run['passed'] else 'FAILED'} "
                  f"T {run['T_s']:.2f} s, error {run['max_terminal_error_m']:.3g} m, "
                  f"{wall:.1f} s", flush=True)
    with open(os.path.join(a.out, "scale.json"), "w") as f:
        json.dump(results, f, indent=1)
    report(a, results)


def report(a, results):
    """The table, and the plot with the fitted growth."""
    bench = results["bench"]
    # The table.
    print("\n| scenario | N | passed | T median (min..max) s | worst error m | wall median (max) s |")
    print("|---|---|---|---|---|---|")
    by = {}
    for r in results["runs"]:
        by.setdefault(r["scenario"], []).append(r)
    for name in by:
        rs = by[name]
        ok = [r for r in rs if r["passed"]]
        Ts = sorted(r["T_s"] for r in ok) or [float("nan")]
        ws = sorted(r["wall_s"] for r in rs)
        n = rs[0]["uavs"]
        err = max((r["max_terminal_error_m"] for r in ok), default=float("nan"))
        print(f"| {name} | {n} | {len(ok)}/{len(rs)} | {Ts[len(Ts) // 2]:.2f} ({Ts[0]:.2f}..{Ts[-1]:.2f}) "
              f"| {err:.3g} | {ws[len(ws) // 2]:.1f} ({ws[-1]:.1f}) |")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("scale_results: matplotlib missing, no plot (python3-matplotlib is for Debian's "
              "/usr/bin/python3)", file=sys.stderr)
        return
    evals = [(k["uavs"], k["us_per_eval"] * 1e-6) for k in bench["kernels"] if k["name"] == "batch"]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ns = [e[0] for e in evals]
    ys = [e[1] * 1e6 for e in evals]
    ax[0].loglog(ns, ys, "o", label="batch kernel, measured")
    if len(set(ns)) >= 2:
        k, b = fit_power(ns, ys)
        xs = [min(ns) * (max(ns) / min(ns)) ** (i / 50) for i in range(51)]
        ax[0].loglog(xs, [k * x ** b for x in xs], "-", label=f"fit {k:.2g} N^{b:.2f}")
        results["fit_eval_us"] = {"a": k, "b": b}
    ax[0].set_xlabel("UAVs N")
    ax[0].set_ylabel("time per evaluation (us)")
    ax[0].legend()
    # Two pipelines: the global search up to 10 UAVs, the constructed start above; the
    # growth is fitted over the constructed plans only.
    for constructed, mark, label in ((False, "s", "global search, median wall"),
                                     (True, "^", "constructed, median wall")):
        per = {}
        for r in results["runs"]:
            if r["passed"] and r["constructed"] == constructed:
                per.setdefault(r["uavs"], []).append(r["wall_s"])
        wn = sorted(per)
        wm = [sorted(per[n])[len(per[n]) // 2] for n in wn]
        if not wn:
            continue
        ax[1].loglog(wn, wm, mark, label=label)
        if constructed and len(wn) >= 2:
            k, b = fit_power(wn, wm)
            xs = [min(wn) * (max(wn) / min(wn)) ** (i / 50) for i in range(51)]
            ax[1].loglog(xs, [k * x ** b for x in xs], "-", label=f"fit {k:.2g} N^{b:.2f}")
            results["fit_constructed_wall_s"] = {"a": k, "b": b}
    ax[1].set_xlabel("UAVs N")
    ax[1].set_ylabel(f"wall time (s, {a.threads} threads)")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "scale.png"), dpi=90)
    with open(os.path.join(a.out, "scale.json"), "w") as f:
        json.dump(results, f, indent=1)
    print(f"\nwrote {a.out}/scale.json and {a.out}/scale.png")


if __name__ == "__main__":
    main()
