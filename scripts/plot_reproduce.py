#!/usr/bin/python3
"""Figures of `apiary reproduce EXPERIMENT --out DIR` (docs/results.md), drawn from the JSON
the command wrote into DIR. `apiary reproduce` calls this itself; run it by hand to redraw.

Usage: scripts/plot_reproduce.py EXPERIMENT DIR
  EXPERIMENT: table2, fig5, fig6-8, fig9, fig10, ablations
Needs Debian's python3-matplotlib (installed by scripts/setup.sh). Exits non-zero, naming
the file, when an input is missing or malformed.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# One colour per algorithm, the same in every figure.
ALG_COLOURS = {
    "pso": "tab:blue",
    "ga": "tab:green",
    "hpsoga": "tab:purple",
    "abc": "tab:orange",
    "mabc": "tab:red",
    "mabc-sequential": "tab:brown",
    "mabc-batch8": "tab:cyan",
    "mabc-batch32": "tab:gray",
    "mabc-mr-wide": "tab:pink",
    "abc-sequential": "tab:olive",
    "best": "black",
}
SCHWEFEL_OPT = -418.9828872724338 * 30  # Generalized Schwefel 2.26, D = 30


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"plot_reproduce: cannot read {path}: {e}")


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)


def uav_colours(n):
    cmap = plt.get_cmap("tab10")
    return [cmap(i % 10) for i in range(n)]


# ---- convergence ----


def positive(y):
    """Values for a log axis: non-positive ones become NaN (a gap, not a crash)."""
    y = np.array(y, dtype=float)
    y[~(y > 0)] = np.nan
    return y


def convergence_axes(ax_cycle, ax_eval, series, problem, shift=0.0, ylabel="mean best J"):
    """Mean best value per cycle (and per evaluation). The frame starts a few cycles in:
    the first populations' rollouts that leave the model score ~1e15 and would flatten
    everything after them; the caption says so."""
    top, bottom = 0.0, math.inf
    for s in series:
        if s["problem"] != problem:
            continue
        J = positive(np.array(s["mean_J"], dtype=float) - shift)
        k = min(len(J) - 1, max(1, len(J) // 40))
        if np.isfinite(J[k:]).any():
            top = max(top, np.nanmax(J[k:]))
            bottom = min(bottom, np.nanmin(J))
    for s in series:
        if s["problem"] != problem:
            continue
        colour = ALG_COLOURS.get(s["algorithm"])
        J = positive(np.array(s["mean_J"], dtype=float) - shift)
        ax_cycle.plot(np.arange(len(J)), J, label=s["algorithm"], color=colour, lw=1.6)
        if ax_eval is not None:
            ev = np.array(s["mean_evaluations"], dtype=float)
            ax_eval.plot(ev, J, label=s["algorithm"], color=colour, lw=1.6)
    for ax, xl in ((ax_cycle, "cycle"), (ax_eval, "evaluations (mean over runs)")):
        if ax is None:
            continue
        ax.set_yscale("log")
        if top > 0 and math.isfinite(bottom):
            ax.set_ylim(bottom / 1.5, top * 1.5)
        ax.set_xlabel(xl)
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    if ax_eval is not None:
        ax_eval.set_xscale("log")


def plot_convergence(d, out_dir, written):
    several = len(d["scenarios"]) > 1
    for problem in d["scenarios"]:
        fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
        convergence_axes(a, b, d["series"], problem, ylabel="mean best objective J (log)")
        a.set_title(f"{problem}: mean of {d['runs']} runs per cycle (the paper's axis)")
        fig.text(0.5, 0.005, "The frame starts after the first cycles, whose rollouts leaving "
                 "the model score ~1e15.", ha="center", fontsize=8)
        b.set_title("the same runs per evaluation (equal cost)")
        suffix = f"_{problem}" if several else ""
        save(fig, out_dir, f"{d['experiment']}_convergence{suffix}.png", written)


# ---- plans ----


def plan_arrays(plan):
    tr = plan["trajectories"]
    t = np.array(tr[0]["t_s"], dtype=float)
    P = np.array([[u["x_m"], u["y_m"], u["z_m"]] for u in tr], dtype=float)  # uav x 3 x time
    if P.ndim != 3 or P.shape[2] != len(t):
        sys.exit("plot_reproduce: a plan's trajectories do not share one time grid")
    return t, P / 1000.0  # km


def target_links(offsets):
    """Nearest-neighbour links of the target points (a minimum spanning tree): the V's two
    arms, the line, the triangle's edges."""
    n = len(offsets)
    inside, links = {0}, []
    while len(inside) < n:
        best = None
        for i in inside:
            for j in range(n):
                if j in inside:
                    continue
                d = np.linalg.norm(offsets[i] - offsets[j])
                if best is None or d < best[0]:
                    best = (d, i, j)
        links.append((best[1], best[2]))
        inside.add(best[2])
    return links


def targets_km(plan, info, P):
    ids = plan["uavs"]
    centre = ids.index(info["centre_uav"])
    offsets = {t["uav"]: np.array(t["offset_m"], dtype=float) / 1000.0 for t in info["targets"]}
    pts = np.array([P[centre, :, -1] + offsets[u] for u in ids])
    return pts, target_links(pts)


def draw_paths(ax3, axh, plan, info, title):
    t, P = plan_arrays(plan)
    cols = uav_colours(P.shape[0])
    pts, links = targets_km(plan, info, P)
    for i, uid in enumerate(plan["uavs"]):
        x, y, z = P[i]
        if ax3 is not None:
            ax3.plot(x, y, z, color=cols[i], lw=1.4, label=f"UAV{uid}")
            ax3.scatter([x[0]], [y[0]], [z[0]], marker="o", color=cols[i], facecolors="none")
            ax3.scatter([x[-1]], [y[-1]], [z[-1]], marker="x", color=cols[i])
        if axh is not None:
            axh.plot(x, y, color=cols[i], lw=1.4, label=f"UAV{uid}")
            axh.plot(x[0], y[0], "o", color=cols[i], mfc="none")
            axh.plot(x[-1], y[-1], "x", color=cols[i])
    for i, j in links:
        if ax3 is not None:
            ax3.plot(*[[pts[i, k], pts[j, k]] for k in range(3)], "k--", lw=1)
        if axh is not None:
            axh.plot([pts[i, 0], pts[j, 0]], [pts[i, 1], pts[j, 1]], "k--", lw=1)
    if ax3 is not None:
        ax3.set_xlabel("x (km)")
        ax3.set_ylabel("y (km)")
        ax3.set_zlabel("altitude z (km)")
        ax3.set_title(title)
        ax3.legend(fontsize=7)
    if axh is not None:
        axh.set_xlabel("x (km)")
        axh.set_ylabel("y (km)")
        axh.set_aspect("equal", adjustable="datalim")
        axh.grid(True, alpha=0.3)
        axh.set_title("horizontal plane (o start, x end, dashes: the target formation)")
        axh.legend(fontsize=7)
    return t, P, cols


def pair_distances(P):
    n = P.shape[0]
    out = []
    for i in range(n):
        for j in range(i + 1, n):
            out.append(((i, j), np.linalg.norm(P[i] - P[j], axis=0)))
    return out


def draw_distances(ax, t, P, plan, info, log):
    ids = plan["uavs"]
    for (i, j), d in pair_distances(P):
        ax.plot(t, d * 1000.0 if log else d, lw=1, label=f"UAV{ids[i]}-UAV{ids[j]}")
    unit = 1000.0 if log else 1.0
    ax.axhline(info["d_comm_m"] / 1000.0 * unit, color="green", lw=1.6, label="d_comm")
    ax.axhline(info["d_safe_m"] / 1000.0 * unit, color="red", lw=1.6, label="d_safe")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance between UAVs (m, log)" if log else "distance between UAVs (km)")
    ax.set_title("pairwise distances")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, ncol=2)


def draw_controls(axes, plan, info, cols):
    keys = (("thrust_n", "thrust F (kN)", 1e-3), ("load_factor", "load factor n (-)", 1.0),
            ("roll_rad", "roll angle phi (deg)", 180.0 / math.pi))
    for ax, (key, label, scale) in zip(axes, keys):
        lo, hi = info["bounds"][key]
        for i, c in enumerate(plan["controls"]):
            segs = c["segments"]
            edges = [s["start_s"] for s in segs] + [segs[-1]["start_s"] + segs[-1]["duration_s"]]
            vals = [s[key] * scale for s in segs]
            ax.stairs(vals, edges, baseline=None, color=cols[i], lw=1.5, label=f"UAV{c['uav']}")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(label)
        ax.set_title(f"{label.split(' (')[0]} (bounds {lo * scale:g} to {hi * scale:g})")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)


def summary_line(plan):
    o = plan["objective"]
    # Never "feasible" or "certified" above a plan that misses the formation: feasible
    # means only J1 = J2 = 0 (docs/objective.md); a search-model plan is not a result.
    err = o["formation_error_m"]
    cert = plan.get("certificate")
    if cert is not None:
        verdict = "certified" if cert["passed"] else f"NOT CERTIFIED ({cert['failure']})"
    else:
        verdict = ("search model only, not certified" if err <= 1.0 else
                   f"NOT REACHED: {err / 1000:.3g} km from the formation (search model)")
    return (f"{plan['optimizer']} seed {plan['seed']}: J = {o['J']:.4g}, T = {o['T']:.1f} s, "
            f"formation error {err:.3g} m, "
            f"pairs {'inside' if o['feasible'] else 'outside'} [d_safe, d_comm]; {verdict}")


def plot_plan_figures(d, out_dir, written):
    """Figures 6-8: trajectories (3-D, horizontal, altitude), distances and controls of the
    V5 plan, and trajectories and distances with d_safe = 5 m; for each plan's algorithm."""
    by = {(p["scenario"], p["algorithm"]): p for p in d["plans"]}
    for alg in sorted({p["algorithm"] for p in d["plans"]}):
        v5 = by.get(("paper_v5", alg))
        if v5:
            plan = load(os.path.join(out_dir, v5["file"]))
            info = d["scenarios"]["paper_v5"]
            fig = plt.figure(figsize=(16, 4.8))
            ax3 = fig.add_subplot(1, 3, 1, projection="3d")
            axh = fig.add_subplot(1, 3, 2)
            axz = fig.add_subplot(1, 3, 3)
            t, P, cols = draw_paths(ax3, axh, plan, info, "3-D trajectories")
            for i, uid in enumerate(plan["uavs"]):
                axz.plot(t, P[i, 2], color=cols[i], lw=1.4, label=f"UAV{uid}")
            axz.set_xlabel("time (s)")
            axz.set_ylabel("altitude z (km)")
            axz.set_title("altitude")
            axz.grid(True, alpha=0.3)
            axz.legend(fontsize=7)
            fig.suptitle("Figure 6, paper_v5: " + summary_line(plan), fontsize=10)
            save(fig, out_dir, f"fig6_{alg}.png", written)

            fig, axes = plt.subplots(1, 4, figsize=(18, 4.5))
            draw_distances(axes[0], t, P, plan, info, log=False)
            draw_controls(axes[1:], plan, info, cols)
            fig.suptitle("Figure 7, paper_v5: " + summary_line(plan), fontsize=10)
            save(fig, out_dir, f"fig7_{alg}.png", written)
        ds = by.get(("paper_v5_dsafe5m", alg))
        if ds:
            plan = load(os.path.join(out_dir, ds["file"]))
            info = d["scenarios"]["paper_v5_dsafe5m"]
            fig = plt.figure(figsize=(12, 4.8))
            axh = fig.add_subplot(1, 2, 1)
            axd = fig.add_subplot(1, 2, 2)
            t, P, cols = draw_paths(None, axh, plan, info, "")
            draw_distances(axd, t, P, plan, info, log=True)
            fig.suptitle("Figure 8, d_safe = 5 m: " + summary_line(plan), fontsize=10)
            save(fig, out_dir, f"fig8_{alg}.png", written)


def plot_scenario_plans(d, out_dir, written):
    """Figures 9a/10a: the best modified-ABC plan's trajectories."""
    for p in d["plans"]:
        plan = load(os.path.join(out_dir, p["file"]))
        info = d["scenarios"][p["scenario"]]
        fig = plt.figure(figsize=(12, 4.8))
        ax3 = fig.add_subplot(1, 2, 1, projection="3d")
        axh = fig.add_subplot(1, 2, 2)
        draw_paths(ax3, axh, plan, info, "3-D trajectories")
        fig.suptitle(f"{d['experiment']}, {p['scenario']}: " + summary_line(plan), fontsize=10)
        save(fig, out_dir, f"{d['experiment']}_trajectories_{p['algorithm']}.png", written)


# ---- table 2 and the ablations ----


def plot_table2(d, out_dir, written):
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, f in zip(axes, ("ackley", "schwefel")):
        shift = SCHWEFEL_OPT if f == "schwefel" else 0.0
        for r in d["rows"]:
            if r["function"] != f:
                continue
            colour = ALG_COLOURS[r["algorithm"]]
            y = positive(np.array(r["mean_curve"], dtype=float) - shift)
            ax.plot(np.arange(len(y)), y, color=colour, lw=1.6, label=f"{r['algorithm']} (ours)")
            for c, m in zip((100, 300, 500), r["paper_mean"]):
                if c < len(y):
                    ax.plot(c, m - shift, "s", color=colour, mfc="none", ms=8)
            ax.plot([], [], "s", color=colour, mfc="none", label=f"{r['algorithm']}: paper's Table 2")
        ax.set_yscale("log")
        ax.set_xlabel("cycle")
        ax.set_ylabel("mean best f" if f == "ackley" else "mean best f - f* (f* = -12569.5)")
        ax.set_title(f"{f}, D = 30, mean of {len(d['rows'][0]['runs'])} runs")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, out_dir, "table2.png", written)


def plot_ablations(d, out_dir, written):
    problems = [s["problem"] for s in d["series"]]
    problems = sorted(set(problems), key=problems.index)
    fig, axes = plt.subplots(1, len(problems), figsize=(6 * len(problems), 4.5))
    for ax, p in zip(np.atleast_1d(axes), problems):
        shift = SCHWEFEL_OPT if p.startswith("schwefel") else 0.0
        ylabel = ("mean best f - f*" if shift else
                  "mean best f" if p.startswith("ackley") else "mean best objective J")
        convergence_axes(ax, None, d["series"], p, shift=shift, ylabel=ylabel)
        ax.set_title(f"{p}: mean of {d['runs']} runs")
    save(fig, out_dir, "ablations.png", written)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    exp, out_dir = sys.argv[1], sys.argv[2]
    d = load(os.path.join(out_dir, f"{exp}.json"))
    written = []
    if exp == "table2":
        plot_table2(d, out_dir, written)
    elif exp in ("fig5", "fig9", "fig10"):
        plot_convergence(d, out_dir, written)
        if exp != "fig5":
            plot_scenario_plans(d, out_dir, written)
    elif exp == "fig6-8":
        plot_plan_figures(d, out_dir, written)
    elif exp == "ablations":
        plot_ablations(d, out_dir, written)
    else:
        sys.exit(f"plot_reproduce: unknown experiment '{exp}' "
                 "(table2, fig5, fig6-8, fig9, fig10, ablations)")
    if not written:
        sys.exit(f"plot_reproduce: {exp}: nothing to draw in {out_dir}")
    for w in written:
        print("wrote", w)


if __name__ == "__main__":
    main()
