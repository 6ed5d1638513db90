#!/usr/bin/python3
"""Figures of one plan file (`apiary plan --output`, docs/plan-format.md): a top view of
every UAV's track, altitude against time, pair distances against time (with d_safe and
d_comm) and the controls against time, as PNG files in OUT_DIR. `apiary plot PLAN --out DIR`
checks the plan file and calls this; run it by hand to redraw.

Usage: scripts/plot_plan.py PLAN OUT_DIR [--scenario YAML] [--d-safe M] [--d-comm M]
           [--target-offset UAV X Y Z]... [--bound NAME LO HI]... [--limits-source TEXT]

d_safe, d_comm, the target formation and the control bounds come from
--d-safe/--d-comm/--target-offset/--bound (what `apiary plot` passes), else from --scenario
YAML (needs Debian's python3-yaml), else from the plan file's `d_safe_m`, `d_comm_m` and
`target_offsets_m` when it records them (older plan files do not). Without them the figures
are drawn without those marks and say so.

Each figure's title names the scenario, T and "certified" only when the plan's
certificate passed; otherwise "NOT CERTIFIED:" and the reason. The same title is stored in
the PNG's Title text field. Needs Debian's python3-matplotlib. Exits non-zero, with one
line naming the file and the field, when an input is missing or malformed.
"""
import argparse
import json
import math
import os
import sys
import tempfile
import textwrap

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
    import numpy as np  # noqa: E402
except ImportError as e:
    sys.exit(f"plot_plan: needs matplotlib and numpy ({e}): install Debian's "
             "python3-matplotlib (apt-get install python3-matplotlib)")

FORMAT = "apiary.plan/1"
EVERY_PAIR_UP_TO = 45  # pairs drawn one by one up to 10 UAVs; above, the closest and furthest


def fail(msg):
    sys.exit(f"plot_plan: {msg}")


def get(obj, key, where, path):
    if not isinstance(obj, dict) or key not in obj:
        fail(f"{path}: {where + '.' if where else ''}{key} is missing: an {FORMAT} file has it")
    return obj[key]


def numbers(v, field, path, n=None):
    if not isinstance(v, list):
        fail(f"{path}: {field} must be an array of numbers")
    if n is not None and len(v) != n:
        fail(f"{path}: {field} has {len(v)} values: must have {n}")
    a = np.array([x if isinstance(x, (int, float)) and not isinstance(x, bool) else math.nan
                  for x in v], dtype=float)
    if not np.isfinite(a).all():
        k = int(np.argmin(np.isfinite(a)))
        fail(f"{path}: {field}[{k}] = {json.dumps(v[k])}: must be a finite number")
    return a


def load_plan(path):
    try:
        with open(path) as f:
            plan = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"cannot read {path}: {e}")
    if not isinstance(plan, dict) or plan.get("format") != FORMAT:
        fail(f"{path}: format must be \"{FORMAT}\": not an apiary plan file")
    ids = get(plan, "uavs", "", path)
    tr = get(plan, "trajectories", "", path)
    if not isinstance(tr, list) or len(tr) != len(ids) or not ids:
        fail(f"{path}: trajectories must have one entry per UAV of uavs ({len(ids)})")
    t = numbers(get(tr[0], "t_s", "trajectories[0]", path), "trajectories[0].t_s", path)
    P = []
    for i, u in enumerate(tr):
        where = f"trajectories[{i}]"
        if not np.array_equal(numbers(get(u, "t_s", where, path), where + ".t_s", path), t):
            fail(f"{path}: {where}.t_s differs from trajectories[0].t_s: one time grid needed")
        P.append([numbers(get(u, k, where, path), f"{where}.{k}", path, len(t))
                  for k in ("x_m", "y_m", "z_m")])
    controls = get(plan, "controls", "", path)
    if not isinstance(controls, list) or len(controls) != len(ids):
        fail(f"{path}: controls must have one entry per UAV of uavs ({len(ids)})")
    return plan, ids, t, np.array(P, dtype=float)  # P: uav x 3 x time, m


def verdict(plan):
    """'certified' only when the certificate passed; otherwise why not."""
    cert = plan.get("certificate")
    if not isinstance(cert, dict):
        return "NOT CERTIFIED: the plan file has no certificate"
    if cert.get("passed") is True:
        return "certified"
    return "NOT CERTIFIED: " + (cert.get("failure") or "the certificate did not pass")


def title(plan):
    T = plan.get("objective", {}).get("T")
    t = f"T = {T:.2f} s" if isinstance(T, (int, float)) else "T unknown"
    return f"{plan.get('scenario', '?')}: {t}, {verdict(plan)}"


def limits_from_scenario(path, ids):
    try:
        import yaml
    except ImportError:
        fail("--scenario needs Debian's python3-yaml (or pass --d-safe and --d-comm)")
    try:
        with open(path) as f:
            s = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        fail(f"cannot read {path}: {e}")
    c = get(s, "constraints", "", path)
    lim = {"d_safe": float(get(c, "d_safe_m", "constraints", path)),
           "d_comm": float(get(c, "d_comm_m", "constraints", path)),
           "targets": {}, "bounds": {}, "source": f"scenario {path}"}
    uavs = [u.get("id") for u in get(s, "uavs", "", path)]
    if uavs != list(ids):
        fail(f"{path}: UAVs {uavs} differ from the plan's {list(ids)}: not this plan's scenario")
    offsets = get(get(s, "target", "", path), "offsets_m", "target", path)
    for uid, o in zip(uavs, offsets):
        lim["targets"][uid] = np.array(o, dtype=float)
    b = s.get("control_bounds", {})
    for key, scale, name in (("thrust_n", 1.0, "thrust_n"), ("load_factor", 1.0, "load_factor"),
                             ("roll_deg", math.pi / 180.0, "roll_rad")):
        if key in b:
            lim["bounds"][name] = (b[key][0] * scale, b[key][1] * scale)
    return lim


def resolve_limits(args, plan, ids):
    lim = {"d_safe": None, "d_comm": None, "targets": {}, "bounds": {}, "source": ""}
    if args.scenario:
        lim = limits_from_scenario(args.scenario, ids)
    else:  # what the plan file records of its scenario, when it does
        for holder in (plan, plan.get("constraints") or {}):
            if isinstance(holder, dict):
                for key in ("d_safe", "d_comm"):
                    v = holder.get(key + "_m")
                    if isinstance(v, (int, float)) and not isinstance(v, bool):
                        lim[key] = float(v)
                        lim["source"] = "the plan file"
        offsets = plan.get("target_offsets_m")
        if isinstance(offsets, list) and len(offsets) == len(ids):
            for i, (uid, o) in enumerate(zip(ids, offsets)):
                lim["targets"][uid] = numbers(o, f"target_offsets_m[{i}]", args.plan, 3)
    if args.d_safe is not None:
        lim["d_safe"] = args.d_safe
    if args.d_comm is not None:
        lim["d_comm"] = args.d_comm
    for uid, x, y, z in args.target_offset or []:
        lim["targets"][int(uid)] = np.array([x, y, z], dtype=float)
    for name, lo, hi in args.bound or []:
        lim["bounds"][name] = (float(lo), float(hi))
    if args.limits_source:
        lim["source"] = args.limits_source
    return lim


def uav_colours(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "turbo")
    return [cmap(i % 10) if n <= 10 else cmap(i / max(1, n - 1)) for i in range(n)]


def save(fig, out_dir, name, plan, extra, written):
    head = title(plan)
    fig.suptitle("\n".join(textwrap.wrap(head, 110)), fontsize=10)
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    # A fresh temporary beside the figure, then a rename: never half a PNG.
    fd, tmp = tempfile.mkstemp(dir=out_dir, prefix=f".{name}.", suffix=".png")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, format="png",
                    metadata={"Title": head, "Description": extra, "Software": "apiary plot"})
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    plt.close(fig)
    written.append(path)


def legend(ax, n):
    if n <= 12:
        ax.legend(fontsize=7)


def target_points(ids, plan, P, lim):
    """Target positions: the centre UAV's final position plus each UAV's offset."""
    if not lim["targets"] or plan.get("centre_uav") not in ids:
        return None
    centre = P[ids.index(plan["centre_uav"]), :, -1]
    if any(u not in lim["targets"] for u in ids):
        return None
    return np.array([centre + lim["targets"][u] for u in ids])


def plot_top_view(plan, ids, t, P, lim, out_dir, written):
    fig, ax = plt.subplots(figsize=(8, 7))
    cols = uav_colours(len(ids))
    targets = target_points(ids, plan, P, lim)
    for i, uid in enumerate(ids):
        x, y = P[i, 0] / 1000.0, P[i, 1] / 1000.0
        ax.plot(x, y, color=cols[i], lw=1.4, label=f"UAV{uid}")
        ax.plot(x[0], y[0], "o", color=cols[i], mfc="none", ms=7)
        ax.plot(x[-1], y[-1], "x", color=cols[i], ms=7)
        if targets is not None:
            ax.plot(targets[i, 0] / 1000.0, targets[i, 1] / 1000.0, "*", color=cols[i], ms=11,
                    mfc="none")
    ax.plot([], [], "ko", mfc="none", label="start")
    ax.plot([], [], "kx", label=f"end (t = {t[-1]:.1f} s)")
    if targets is not None:
        ax.plot([], [], "k*", mfc="none", ms=11, label="target (centre UAV's end + offset)")
        note = "o start, x end, * target"
    else:
        note = "o start, x end (no target formation: pass --scenario)"
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.set_title(f"top view: {note}", fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    if len(ids) > 12:  # the markers' key only: a label per UAV would hide the tracks
        handles, labels = handles[len(ids):], labels[len(ids):]
    ax.legend(handles, labels, fontsize=7)
    save(fig, out_dir, "top_view.png", plan, note, written)


def plot_altitude(plan, ids, t, P, lim, out_dir, written):
    fig, ax = plt.subplots(figsize=(9, 5))
    cols = uav_colours(len(ids))
    targets = target_points(ids, plan, P, lim)
    for i, uid in enumerate(ids):
        ax.plot(t, P[i, 2] / 1000.0, color=cols[i], lw=1.4, label=f"UAV{uid}")
        if targets is not None:
            ax.plot(t[-1], targets[i, 2] / 1000.0, "*", color=cols[i], ms=11, mfc="none")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("altitude z (km)")
    ax.grid(True, alpha=0.3)
    note = "* target altitude at T" if targets is not None else "no targets: pass --scenario"
    ax.set_title(f"altitude ({note})", fontsize=9)
    legend(ax, len(ids))
    save(fig, out_dir, "altitude.png", plan, note, written)


def plot_pairs(plan, ids, t, P, lim, out_dir, written):
    fig, ax = plt.subplots(figsize=(10, 5.5))
    n = len(ids)
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    if len(pairs) <= EVERY_PAIR_UP_TO:
        for i, j in pairs:
            d = np.linalg.norm(P[i] - P[j], axis=0) / 1000.0
            ax.plot(t, d, lw=1, label=f"UAV{ids[i]}-UAV{ids[j]}")
        what = "every pair"
    elif pairs:
        lo = np.full(len(t), np.inf)
        hi = np.zeros(len(t))
        for i, j in pairs:
            d = np.linalg.norm(P[i] - P[j], axis=0) / 1000.0
            lo, hi = np.minimum(lo, d), np.maximum(hi, d)
        ax.plot(t, lo, color="tab:blue", lw=1.4, label="closest pair")
        ax.plot(t, hi, color="tab:orange", lw=1.4, label="furthest pair")
        what = f"closest and furthest of {len(pairs)} pairs"
    notes = [what + " at the plan file's samples"]
    if lim["d_safe"] is not None:
        ax.axhline(lim["d_safe"] / 1000.0, color="red", lw=1.6, ls="--",
                   label=f"d_safe = {lim['d_safe']:g} m")
        notes.append(f"d_safe = {lim['d_safe']:g} m")
    if lim["d_comm"] is not None:
        ax.axhline(lim["d_comm"] / 1000.0, color="green", lw=1.6, ls="--",
                   label=f"d_comm = {lim['d_comm']:g} m")
        notes.append(f"d_comm = {lim['d_comm']:g} m")
    if lim["d_safe"] is None and lim["d_comm"] is None:
        notes.append("d_safe, d_comm unknown: pass --scenario")
    elif lim["source"]:
        notes.append(f"from {lim['source']}")
    cert = plan.get("certificate")
    if isinstance(cert, dict) and isinstance(cert.get("min_pair_distance_m"), (int, float)) \
            and isinstance(cert.get("min_pair_time_s"), (int, float)):
        ax.plot(cert["min_pair_time_s"], cert["min_pair_distance_m"] / 1000.0, "kv", ms=8,
                label=f"certificate's closest: {cert['min_pair_distance_m']:.1f} m")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance between UAVs (km)")
    ax.grid(True, alpha=0.3)
    ax.set_title("pair distances (" + "; ".join(notes) + ")", fontsize=9)
    ax.legend(fontsize=6, ncol=2)
    save(fig, out_dir, "pair_distances.png", plan, "; ".join(notes), written)


def plot_controls(plan, ids, lim, out_dir, written):
    keys = (("thrust_n", "thrust F (kN)", 1e-3), ("load_factor", "load factor n (-)", 1.0),
            ("roll_rad", "roll angle phi (deg)", 180.0 / math.pi))
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    cols = uav_colours(len(ids))
    path = "controls"
    for ax, (key, label, scale) in zip(axes, keys):
        for i, c in enumerate(plan["controls"]):
            segs = c.get("segments") if isinstance(c, dict) else None
            if not isinstance(segs, list) or not segs:
                fail(f"{path}[{i}].segments must be a non-empty array")
            try:
                edges = [float(s["start_s"]) for s in segs]
                edges.append(float(segs[-1]["start_s"]) + float(segs[-1]["duration_s"]))
                vals = [float(s[key]) * scale for s in segs]
            except (KeyError, TypeError, ValueError):
                fail(f"{path}[{i}].segments: each needs start_s, duration_s and {key}")
            ax.stairs(vals, edges, baseline=None, color=cols[i], lw=1.5,
                      label=f"UAV{c.get('uav', ids[i])}")
        title_text = label.split(" (")[0]
        if key in lim["bounds"]:
            lo, hi = lim["bounds"][key]
            for b in (lo, hi):
                ax.axhline(b * scale, color="grey", lw=1, ls=":")
            title_text += f" (bounds {lo * scale:g} to {hi * scale:g}, dotted)"
        ax.set_ylabel(label)
        ax.set_title(title_text, fontsize=9)
        ax.grid(True, alpha=0.3)
        legend(ax, len(ids))
    axes[-1].set_xlabel("time (s)")
    save(fig, out_dir, "controls.png", plan, "thrust, load factor, roll per UAV", written)


def main():
    ap = argparse.ArgumentParser(description="Figures of one apiary plan file (PNG).")
    ap.add_argument("plan", help="the plan file (apiary plan --output)")
    ap.add_argument("out_dir", help="directory for the PNG files (created if missing)")
    ap.add_argument("--scenario", help="the plan's scenario YAML (needs python3-yaml)")
    ap.add_argument("--d-safe", type=float, help="d_safe (m), drawn on the distance figure")
    ap.add_argument("--d-comm", type=float, help="d_comm (m), drawn on the distance figure")
    ap.add_argument("--target-offset", nargs=4, action="append", type=float,
                    metavar=("UAV", "X", "Y", "Z"),
                    help="a UAV's target offset from the centre UAV (m); repeat per UAV")
    ap.add_argument("--bound", nargs=3, action="append", metavar=("NAME", "LO", "HI"),
                    help="a control's bounds: thrust_n, load_factor or roll_rad")
    ap.add_argument("--limits-source", help="where the limits came from, for the figures")
    args = ap.parse_args()
    plan, ids, t, P = load_plan(args.plan)
    lim = resolve_limits(args, plan, ids)
    try:
        os.makedirs(args.out_dir, exist_ok=True)
    except OSError as e:
        fail(f"cannot create {args.out_dir}: {e}")
    written = []
    plot_top_view(plan, ids, t, P, lim, args.out_dir, written)
    plot_altitude(plan, ids, t, P, lim, args.out_dir, written)
    plot_pairs(plan, ids, t, P, lim, args.out_dir, written)
    plot_controls(plan, ids, lim, args.out_dir, written)
    for w in written:
        print("wrote", w)


if __name__ == "__main__":
    main()
