#!/usr/bin/env python3
"""Writes the large-swarm scenarios of config/scenarios (docs/scenarios.md).

Usage: scripts/make_scenarios.py [OUTDIR]   (default: config/scenarios)

Each scenario is a start formation, a target formation and an assignment of UAVs to
target slots. The assignment is the one with the least total squared displacement once
both formations are centred on their centroids (an optimal assignment, Hungarian method),
so that no UAV is sent across the swarm for nothing. The centre UAV m is the one that
starts nearest the start centroid; the target offsets are relative to its slot. Every UAV
starts level at 200 m/s heading +y (the paper's convention), at one altitude.
The script is deterministic: running it again writes the same files.
"""
import math
import os
import sys

AIRFRAME = """airframe:                 # Section 4 of the paper
  gravity_mps2: 9.81
  air_density_kgpm3: 1.29
  wing_area_m2: 21.5
  drag_coefficient: 0.08
  weight_n: 5000
control_bounds:           # Table 5, per segment
  thrust_n: [1, 200000]
  load_factor: [-10, 20]
  roll_deg: [-90, 90]
"""

TAIL = """cptd:
  segments: 5             # n_p, as the paper's V5
  dt_p_s: [1, 100]        # our choice: the paper leaves the bounds of dt_p open
  substeps: 20            # the global search model: RK4 steps per segment (the paper's reading)
  max_step_s: 0.1         # the accurate planning model: RK4 steps of at most 0.1 s
  reference_step_s: 0.0125  # the accuracy reference (certificates, the agents' flight)
objective:
  sigma1: 1.0e7           # Section 4
  sigma2: 1.0e7
  sigma3: 1.0e5
  length_unit_m: 1000     # J1, J2 in km*s and J3 in km^2 (our reading: Table 3 is in km)
  model_limits:           # our choice: where the model (1/v, 1/cos(gamma)) stops being trusted
    v_min_mps: 1
    gamma_max_deg: 85.9437  # 1.5 rad
  nonphysical:
    mode: graded          # our choice: P (2 - time inside / T), docs/objective.md; `flat`: P
    penalty: 1.0e15
"""


def grid(cols, rows, s):
    """cols x rows points, s apart, row 0 in front (+y), centred on x."""
    return [((c - (cols - 1) / 2) * s, -r * s) for r in range(rows) for c in range(cols)]


def wedge(rows, s):
    """A filled wedge: row k (k = 0 in front) holds rows[k] points, s apart, centred."""
    pts = []
    for k, n in enumerate(rows):
        for c in range(n):
            pts.append(((c - (n - 1) / 2) * s, -k * s * math.sqrt(3) / 2))
    return pts


def hungarian(cost):
    """Minimum-cost perfect assignment of a square matrix: a[i] = column of row i."""
    n = len(cost)
    inf = float("inf")
    u = [0.0] * (n + 1)
    v = [0.0] * (n + 1)
    p = [0] * (n + 1)
    way = [0] * (n + 1)
    for i in range(1, n + 1):
        p[0] = i
        j0 = 0
        minv = [inf] * (n + 1)
        used = [False] * (n + 1)
        while True:
            used[j0] = True
            i0, delta, j1 = p[j0], inf, 0
            for j in range(1, n + 1):
                if not used[j]:
                    cur = cost[i0 - 1][j - 1] - u[i0] - v[j]
                    if cur < minv[j]:
                        minv[j], way[j] = cur, j0
                    if minv[j] < delta:
                        delta, j1 = minv[j], j
            for j in range(n + 1):
                if used[j]:
                    u[p[j]] += delta
                    v[j] -= delta
                else:
                    minv[j] -= delta
            j0 = j1
            if p[j0] == 0:
                break
        while True:
            j1 = way[j0]
            p[j0] = p[j1]
            j0 = j1
            if j0 == 0:
                break
    a = [0] * n
    for j in range(1, n + 1):
        a[p[j] - 1] = j - 1
    return a


def centred(pts):
    cx = sum(p[0] for p in pts) / len(pts)
    cy = sum(p[1] for p in pts) / len(pts)
    return [(p[0] - cx, p[1] - cy) for p in pts]


def pair_range(pts):
    d = [math.dist(a, b) for i, a in enumerate(pts) for b in pts[i + 1:]]
    return min(d), max(d)


def write(outdir, name, description, start_text, target_text, start, target, d_safe, d_comm):
    n = len(start)
    assert len(target) == n
    for label, pts in (("start", start), ("target", target)):
        lo, hi = pair_range(pts)
        assert lo > d_safe and hi < d_comm, (name, label, lo, hi)
    cs, ct = centred(start), centred(target)
    slot = hungarian([[math.dist(a, b) ** 2 for b in ct] for a in cs])
    m = min(range(n), key=lambda i: math.hypot(*cs[i]))
    lines = [
        f"# {description}",
        "# Written by scripts/make_scenarios.py (docs/scenarios.md); edit the script, not this file.",
        "# Units are in the key names (m, s, deg, N); angles are converted to rad on load.",
        f"name: {name}",
        f'description: "{description}"',
        AIRFRAME.rstrip("\n"),
        "constraints:",
        f"  d_safe_m: {d_safe:g}",
        f"  d_comm_m: {d_comm:g}",
        "  formation_tolerance_m: 1   # a plan passes its certificate only with every UAV this close to its place",
        f"centre_uav: {m + 1}             # the UAV that starts nearest the centroid",
        f"# Start: {start_text}; level at 200 m/s heading +y.",
        "uavs:",
    ]
    for i, (x, y) in enumerate(start):
        lines += [
            f"  - id: {i + 1}",
            f"    position_m: [{x:.0f}, {y:.0f}, 0]",
            "    speed_mps: 200",
            "    flight_path_deg: 0",
            "    heading_deg: 90",
        ]
    lines += [
        "target:",
        f"  # {target_text}, relative to UAV{m + 1}'s slot; UAV i takes the slot of the",
        "  # least total squared displacement (scripts/make_scenarios.py).",
        "  offsets_m:",
    ]
    tm = target[slot[m]]
    for i in range(n):
        t = target[slot[i]]
        lines.append(f"    - [{t[0] - tm[0]:.0f}, {t[1] - tm[1]:.0f}, 0]")
    text = "\n".join(lines) + "\n" + TAIL
    path = os.path.join(outdir, name + ".yaml")
    with open(path, "w") as f:
        f.write(text)
    print(f"wrote {path} ({n} UAVs, centre UAV{m + 1})")


def main():
    outdir = sys.argv[1] if len(sys.argv) > 1 else "config/scenarios"
    # 20 UAVs, the paper's separation (d_safe 5 km, d_comm 45 km), 6 km spacing.
    g20 = grid(4, 5, 6000)
    w20 = wedge([2, 3, 4, 5, 6], 6000)
    write(outdir, "grid20_wedge",
          "20 UAVs from a 4 x 5 grid into a wedge (rows of 2..6), 6 km apart, one altitude.",
          "a 4-column x 5-row grid, 6 km apart", "A wedge, rows of 2, 3, 4, 5, 6 UAVs 6 km apart",
          g20, w20, 5000, 45000)
    write(outdir, "wedge20_grid",
          "20 UAVs from a wedge (rows of 2..6) into a 4 x 5 grid, 6 km apart (the mirror task).",
          "a wedge, rows of 2, 3, 4, 5, 6 UAVs 6 km apart", "A 4-column x 5-row grid, 6 km apart",
          w20, g20, 5000, 45000)
    # 50 UAVs: d_safe 2 km (10 s at 200 m/s), d_comm 45 km, 4 km spacing: 50 UAVs at the
    # paper's 5 km separation do not fit a 45 km communication range in a plane with room.
    g50 = grid(5, 10, 4000)
    w50 = wedge([4, 5, 6, 7, 8, 9, 11], 4000)
    write(outdir, "grid50_wedge",
          "50 UAVs from a 5 x 10 grid into a wedge (rows of 4..9 and 11), 4 km apart, one altitude.",
          "a 5-column x 10-row grid, 4 km apart", "A wedge, rows of 4, 5, 6, 7, 8, 9, 11 UAVs 4 km apart",
          g50, w50, 2000, 45000)
    write(outdir, "wedge50_grid",
          "50 UAVs from a wedge (rows of 4..9 and 11) into a 5 x 10 grid, 4 km apart (the mirror task).",
          "a wedge, rows of 4, 5, 6, 7, 8, 9, 11 UAVs 4 km apart", "A 5-column x 10-row grid, 4 km apart",
          w50, g50, 2000, 45000)


if __name__ == "__main__":
    main()
