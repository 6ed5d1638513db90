#!/usr/bin/python3
"""Convergence plots of `apiary compare` results: median best J over the seeds against
evaluations (log-log), one line per optimiser, one figure per scenario.

Usage: scripts/plot_compare.py out/compare-full/results.json [OUT_DIR]
Needs Debian's python3-matplotlib (installed by scripts/setup.sh).
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    path = sys.argv[1]
    out_dir = sys.argv[2] if len(sys.argv) > 2 else os.path.dirname(path)
    data = json.load(open(path))
    runs = data["runs"]
    scenarios = sorted({r["scenario"] for r in runs}, key=lambda s: [r["scenario"] for r in runs].index(s))
    optimizers = []
    for r in runs:
        if r["optimizer"] not in optimizers:
            optimizers.append(r["optimizer"])
    grid = np.logspace(np.log10(300), np.log10(data["evaluations"]), 120)
    written = []
    for sc in scenarios:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for opt in optimizers:
            curves = []
            for r in runs:
                if r["scenario"] != sc or r["optimizer"] != opt:
                    continue
                ev = np.array(r["convergence"]["evaluations"], dtype=float)
                J = np.array(r["convergence"]["J"], dtype=float)
                # best-so-far J at each grid point (step function of the trace)
                idx = np.searchsorted(ev, grid, side="right") - 1
                curve = np.where(idx >= 0, J[np.clip(idx, 0, len(J) - 1)], np.nan)
                curves.append(curve)
            if not curves:
                continue
            med = np.nanmedian(np.array(curves), axis=0)
            ax.plot(grid, med, label=opt, linewidth=1.6)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("evaluations")
        ax.set_ylabel("best objective J (median over seeds)")
        ax.set_title(f"{sc}: {data['seeds']} seeds, {data['evaluations']:,} evaluations per run")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        png = os.path.join(out_dir, f"convergence_{sc}.png")
        fig.savefig(png, dpi=110)
        plt.close(fig)
        written.append(png)
    for w in written:
        print("wrote", w)


if __name__ == "__main__":
    main()
