#!/usr/bin/python3
"""Figures of a recording made by `apiary-station record FILE` (docs/recording.md), in the
style of `apiary reproduce` (scripts/plot_reproduce.py):

  trajectories.png  planned (dashed) and flown (solid) tracks: top view and altitude over time,
                    with the target formation (squares) and breaches (red circles)
  distances.png     flown pair distances over time with the d_safe and d_comm lines
  controls.png      each UAV's thrust, load factor and roll over time (every revision from
                    its start until the next one's)
  planner.png       the planner's convergence (best J per evaluation) and its phases over time

Usage: scripts/plot_recording.py FILE OUTDIR
Needs Debian's python3-matplotlib. Reads the file line by line: a recording cut short (no
"end" record, a last line cut in half) is still drawn, with a warning. Exits non-zero,
naming the file, when it is not a recording or holds nothing to draw.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_reproduce import save, target_links, uav_colours  # noqa: E402

PHASES = ["idle", "waiting-for-states", "optimising", "done", "failed", "revised", "complete",
          "conflict"]


def read(path):
    """The records of a recording: (header, records, warnings)."""
    try:
        f = open(path)
    except OSError as e:
        sys.exit(f"plot_recording: cannot read {path}: {e}")
    header, records, warnings = None, [], []
    with f:
        lines = f.read().split("\n")
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            r = json.loads(line)
        except ValueError as e:
            last = all(not x.strip() for x in lines[n:])
            if last:
                warnings.append(f"line {n} is cut short (an interrupted recording): skipped")
                continue
            sys.exit(f"plot_recording: {path}:{n}: not JSON: {e}")
        if n == 1:
            if r.get("record") != "header" or r.get("format") != "apiary-recording":
                sys.exit(f"plot_recording: {path}: the first line is not an apiary-recording header")
            if r.get("version") != 1:
                sys.exit(f"plot_recording: {path}: format version {r.get('version')}: this "
                         "script reads version 1")
            header = r
            continue
        records.append(r)
    if header is None:
        sys.exit(f"plot_recording: {path}: empty")
    if not records or records[-1].get("record") != "end":
        warnings.append("no end record: the recording was interrupted")
    return header, records, warnings


class Recording:
    def __init__(self, header, records):
        self.header = header
        self.scenario = header.get("scenario") or {}
        self.states, self.plans, self.tracks = {}, {}, {}
        self.statuses, self.reports, self.flagged = [], [], 0
        for r in records:
            kind = r.get("record")
            if kind == "planned_track":
                self.tracks.setdefault(r["uav_id"], []).append(r)
                continue
            if kind != "sample":
                continue
            if r.get("flags"):
                self.flagged += 1
                continue
            s, t = r["sample"], r["type"]
            if t == "UavState_":
                self.states.setdefault(s["uav_id"], []).append(s)
            elif t == "ControlPlan_":
                self.plans.setdefault(s["uav_id"], {})[s["plan_id"]] = s
            elif t == "PlannerStatus_":
                self.statuses.append((r["t_recv_ns"], s))
            elif t == "AgentReport_":
                self.reports.append(s)
        self.ids = sorted(set(self.states) | set(self.plans) | set(self.tracks))
        self.flown = {}
        for uid, v in self.states.items():
            v.sort(key=lambda s: s["sim_time_s"])
            self.flown[uid] = np.array([[s["sim_time_s"], s["x_m"], s["y_m"], s["z_m"]] for s in v],
                                       dtype=float)

    def latest_plan(self, uid):
        plans = list(self.plans.get(uid, {}).values())
        return max(plans, key=lambda p: (p["job_id"], p["revision"])) if plans else None

    def limits(self):
        """d_safe and d_comm: the latest plan's, else the scenario's."""
        for uid in self.ids:
            p = self.latest_plan(uid)
            if p:
                return p["d_safe_m"], p["d_comm_m"]
        return self.scenario.get("d_safe_m"), self.scenario.get("d_comm_m")

    def targets_km(self):
        """The target formation where the flight ended: the centre UAV's last flown position
        (else its planned end) plus each UAV's offset from the plans."""
        plans = {uid: self.latest_plan(uid) for uid in self.ids}
        plans = {u: p for u, p in plans.items() if p}
        if not plans:
            return None, []
        centre = next(iter(plans.values()))["centre_uav_id"]
        if centre in self.flown and len(self.flown[centre]):
            c = self.flown[centre][-1, 1:4]
        elif centre in plans:
            p = plans[centre]
            c = np.array([p["predicted_x_m"], p["predicted_y_m"], p["predicted_z_m"]])
        else:
            return None, []
        pts = np.array([c + np.array([p["target_offset_x_m"], p["target_offset_y_m"],
                                      p["target_offset_z_m"]]) for p in plans.values()]) / 1000.0
        return pts, target_links(pts)


def plot_trajectories(rec, out_dir, written):
    cols = uav_colours(len(rec.ids))
    fig, (axh, axz) = plt.subplots(1, 2, figsize=(14, 5.2))
    for i, uid in enumerate(rec.ids):
        for k, tr in enumerate(sorted(rec.tracks.get(uid, []), key=lambda r: (r["job_id"], r["revision"]))):
            x, y, z = (np.array(tr[a], dtype=float) / 1000.0 for a in ("x_m", "y_m", "z_m"))
            label = f"UAV{uid} planned" if k == 0 else None
            # On top of the flown track, which it matches where nothing disturbs the flight.
            axh.plot(x, y, "--", color=cols[i], lw=1.1, label=label, zorder=3)
            axz.plot(tr["t_s"], z, "--", color=cols[i], lw=1.1, label=label, zorder=3)
        f = rec.flown.get(uid)
        if f is not None and len(f):
            axh.plot(f[:, 1] / 1000, f[:, 2] / 1000, color=cols[i], lw=3.0, alpha=0.45,
                     label=f"UAV{uid} flown")
            axh.plot(f[0, 1] / 1000, f[0, 2] / 1000, "o", color=cols[i], mfc="none")
            axh.plot(f[-1, 1] / 1000, f[-1, 2] / 1000, "x", color=cols[i])
            axz.plot(f[:, 0], f[:, 3] / 1000, color=cols[i], lw=3.0, alpha=0.45,
                     label=f"UAV{uid} flown")
    pts, links = rec.targets_km()
    if pts is not None:
        for i, j in links:
            axh.plot([pts[i, 0], pts[j, 0]], [pts[i, 1], pts[j, 1]], "k--", lw=1)
        axh.plot(pts[:, 0], pts[:, 1], "ks", mfc="none", ms=7, label="target")
    for b in rec.reports:
        if b["kind"] in (2, 3) and b["uav_id"] in rec.flown:
            f = rec.flown[b["uav_id"]]
            k = int(np.argmin(np.abs(f[:, 0] - b["sim_time_s"])))
            axh.plot(f[k, 1] / 1000, f[k, 2] / 1000, "o", color="red", ms=12, mfc="none", mew=2)
    axh.set_xlabel("x (km)")
    axh.set_ylabel("y (km)")
    axh.set_aspect("equal", adjustable="datalim")
    axh.grid(True, alpha=0.3)
    axh.set_title("top view (o start, x end, dashes: planned; squares: the target formation)")
    axh.legend(fontsize=6, ncol=2)
    axz.set_xlabel("simulated time (s)")
    axz.set_ylabel("altitude z (km)")
    axz.set_title("altitude")
    axz.grid(True, alpha=0.3)
    axz.legend(fontsize=6, ncol=2)
    fig.suptitle(title(rec), fontsize=10)
    save(fig, out_dir, "trajectories.png", written)


def common_grid(rec):
    """Every UAV's flown positions interpolated on one time grid (where all have states)."""
    fl = [rec.flown[u] for u in rec.ids if u in rec.flown and len(rec.flown[u]) > 1]
    if len(fl) < 2 or len(fl) != len(rec.ids):
        return None, None
    t0, t1 = max(f[0, 0] for f in fl), min(f[-1, 0] for f in fl)
    if not t1 > t0:
        return None, None
    t = np.linspace(t0, t1, 2000)
    P = np.array([[np.interp(t, f[:, 0], f[:, k]) for k in (1, 2, 3)] for f in fl])
    return t, P


def plot_distances(rec, out_dir, written):
    t, P = common_grid(rec)
    fig, ax = plt.subplots(figsize=(9, 4.8))
    if t is not None:
        n = P.shape[0]
        for i in range(n):
            for j in range(i + 1, n):
                d = np.linalg.norm(P[i] - P[j], axis=0)
                ax.plot(t, d / 1000, lw=1, label=f"UAV{rec.ids[i]}-UAV{rec.ids[j]}")
    d_safe, d_comm = rec.limits()
    if d_comm:
        ax.axhline(d_comm / 1000, color="green", lw=1.6, label="d_comm")
    if d_safe:
        ax.axhline(d_safe / 1000, color="red", lw=1.6, label="d_safe")
    for b in rec.reports:
        if b["kind"] in (2, 3):
            ax.plot(b["sim_time_s"], b["distance_m"] / 1000, "o", color="red", mfc="none", ms=9)
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("distance between UAVs (km)")
    ax.set_title("flown pair distances" + ("" if t is not None else " (no common states)"))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=6, ncol=2)
    fig.suptitle(title(rec), fontsize=10)
    save(fig, out_dir, "distances.png", written)


def plot_controls(rec, out_dir, written):
    keys = (("thrust_n", "thrust F (kN)", 1e-3), ("load_factor", "load factor n (-)", 1.0),
            ("roll_rad", "roll angle phi (deg)", 180.0 / math.pi))
    bounds = rec.scenario.get("bounds", {})
    cols = uav_colours(len(rec.ids))
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    for ax, (key, label, scale) in zip(axes, keys):
        for i, uid in enumerate(rec.ids):
            plans = sorted(rec.plans.get(uid, {}).values(), key=lambda p: (p["job_id"], p["revision"]))
            for k, p in enumerate(plans):
                vals = [v * scale for v in p[key]]
                edges = [p["start_sim_time_s"] + s * p["dt_p_s"] for s in range(len(vals) + 1)]
                if k + 1 < len(plans):  # until the next revision starts
                    cut = plans[k + 1]["start_sim_time_s"]
                    m = sum(1 for e in edges[:-1] if e < cut)
                    vals, edges = vals[:m], edges[:m] + [min(edges[m], cut)] if m else []
                if vals:
                    ax.stairs(vals, edges, baseline=None, color=cols[i], lw=1.5,
                              label=f"UAV{uid}" if k == 0 else None)
        if key in bounds:
            lo, hi = bounds[key]
            ax.set_title(f"{label.split(' (')[0]} (bounds {lo * scale:g} to {hi * scale:g})")
        else:
            ax.set_title(label.split(" (")[0])
        ax.set_xlabel("simulated time (s)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title(rec), fontsize=10)
    save(fig, out_dir, "controls.png", written)


def plot_planner(rec, out_dir, written):
    if not rec.statuses:
        return
    fig, (a, b) = plt.subplots(1, 2, figsize=(14, 4.5))
    t0 = rec.statuses[0][0]
    jobs = sorted({s["job_id"] for _, s in rec.statuses})
    for job in jobs:
        pts = [(s["evaluations"], s["best_j"]) for _, s in rec.statuses
               if s["job_id"] == job and s["phase"] == 2 and isinstance(s["best_j"], (int, float))
               and s["best_j"] > 0]
        if pts:
            ev, j = zip(*pts)
            a.plot(ev, j, lw=1.6, label=f"job {job}")
    a.set_yscale("log")
    a.set_xlabel("evaluations")
    a.set_ylabel("best objective J (log)")
    a.set_title("the planner's convergence (status samples while optimising)")
    a.grid(True, which="both", alpha=0.3)
    if a.lines:
        a.legend(fontsize=8)
    ts = [(t - t0) / 1e9 for t, _ in rec.statuses]
    ph = [s["phase"] for _, s in rec.statuses]
    b.step(ts, ph, where="post", color="black", lw=1.4)
    b.plot(ts, ph, "k.", ms=4)
    b.set_yticks(range(len(PHASES)))
    b.set_yticklabels(PHASES, fontsize=8)
    b.set_xlabel("wall time since the first status (s)")
    b.set_title("planner phases")
    b.grid(True, alpha=0.3)
    fig.suptitle(title(rec), fontsize=10)
    save(fig, out_dir, "planner.png", written)


def title(rec):
    name = rec.scenario.get("name", "?")
    d_safe, d_comm = rec.limits()
    breaches = sum(1 for r in rec.reports if r["kind"] in (2, 3))
    return (f"recording of domain {rec.header.get('domain')}, scenario {name}: {len(rec.ids)} UAVs, "
            f"d_safe {d_safe} m, d_comm {d_comm} m, {breaches} breaches reported, "
            f"{rec.flagged} flagged samples")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    path, out_dir = sys.argv[1], sys.argv[2]
    header, records, warnings = read(path)
    for w in warnings:
        print(f"plot_recording: {path}: {w}", file=sys.stderr)
    rec = Recording(header, records)
    if not rec.ids:
        sys.exit(f"plot_recording: {path}: no UAV state or plan to draw")
    os.makedirs(out_dir, exist_ok=True)
    written = []
    plot_trajectories(rec, out_dir, written)
    plot_distances(rec, out_dir, written)
    plot_controls(rec, out_dir, written)
    plot_planner(rec, out_dir, written)
    for w in written:
        print("wrote", w)


if __name__ == "__main__":
    main()
