#!/usr/bin/env python3
"""Writes tests/formations/*.yaml: formations that no shipped scenario contains (N = 6-16,
different shapes), written as a user would from docs/configuration.md: minimal files, the
paper's airframe, bounds, d_safe = 5 km and d_comm = 45 km, every optional key at its default.
They measure how the default pipeline does on problems nobody tuned for (docs/results.md,
"Formations nobody tuned for"; scripts/formation_results.sh). Usage: scripts/make_formations.py"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "tests", "formations")


def write(name, what, start, target, centre, heading=90.0, speed=200.0):
    assert len(start) == len(target)
    cx, cy, cz = target[centre]
    lines = [f"# {what} (scripts/make_formations.py; the paper's airframe and limits)",
             f"name: {name}",
             "constraints: {d_safe_m: 5000, d_comm_m: 45000}",
             f"centre_uav: {centre + 1}",
             "uavs:"]
    for i, (x, y, z) in enumerate(start):
        lines.append(f"  - {{id: {i + 1}, position_m: [{x:.0f}, {y:.0f}, {z:.0f}], "
                     f"speed_mps: {speed:g}, heading_deg: {heading:g}}}")
    lines.append("target:")
    lines.append("  offsets_m:")
    for (x, y, z) in target:
        lines.append(f"    - [{x - cx:.0f}, {y - cy:.0f}, {z - cz:.0f}]")
    with open(os.path.join(OUT, name + ".yaml"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    os.makedirs(OUT, exist_ok=True)
    # 6: line abreast (7 km apart, stepped altitudes) into a hexagon of radius 10 km.
    start = [((i - 2.5) * 7000, 0, (i % 2) * 1500) for i in range(6)]
    hexa = [(10000 * math.cos(math.radians(60 * i)), 10000 * math.sin(math.radians(60 * i)), 0)
            for i in range(6)]
    write("line6_hexagon", "6 UAVs from line abreast into a hexagon", start, hexa, 0)
    # 8: two columns into a diamond (a square turned 45 degrees, with a 4-UAV inner square).
    start = [(-6000 + 12000 * (i % 2), -7000 * (i // 2), -1000 * (i // 2)) for i in range(8)]
    diamond = [(0, 16000, 0), (16000, 0, 0), (0, -16000, 0), (-16000, 0, 0),
               (0, 6000, 0), (6000, 0, 0), (0, -6000, 0), (-6000, 0, 0)]
    write("columns8_diamond", "8 UAVs from two columns into a diamond", start, diamond, 4)
    # 9: a loose column into a V, as the 9-UAV formation (the V of paper_v5, wider).
    start = [(((-1) ** i) * 2000 * (i % 3), -5000 * i, 500 * (i % 3)) for i in range(9)]
    v9 = [(5500 * (i - 4), -5000 * abs(i - 4), 0) for i in range(9)]
    write("column9_v", "9 UAVs from a loose column into a V", start, v9, 4)
    # 10: a 2 x 5 box into an echelon (a diagonal line).
    start = [(-14000 + 7000 * (i % 5), -8000 * (i // 5), 1000 * (i // 5)) for i in range(10)]
    ech = [(4000 * (i % 5) - 8000, -3100 * (i % 5) + 6000 - 7000 * (i // 5), 0) for i in range(10)]
    write("box10_echelon", "10 UAVs from a 2 x 5 box into two echelons", start, ech, 0)
    # 12: a ring into two rows (a staggered line abreast).
    ring = [(18000 * math.cos(2 * math.pi * i / 12), 18000 * math.sin(2 * math.pi * i / 12),
             (i % 3 - 1) * 1000) for i in range(12)]
    rows = [(-16500 + 6000 * (i % 6) + 3000 * (i // 6), -6000 * (i // 6), 0) for i in range(12)]
    write("ring12_rows", "12 UAVs from a ring into two staggered rows", ring, rows, 2)
    # 16: a 4 x 4 grid into a chevron with a tail.
    grid = [(-10500 + 7000 * (i % 4), -7000 * (i // 4), 800 * (i % 2)) for i in range(16)]
    chev = [(5500 * k, -4500 * abs(k), 0) for k in range(-3, 4)]          # the chevron's 7
    chev += [(5500 * k, -4500 * abs(k) - 6500, 0) for k in range(-3, 4)]  # a second, behind
    chev += [(0, -13000 - 6000, 0), (0, -13000 - 12000, 0)]               # the tail
    write("grid16_chevron", "16 UAVs from a 4 x 4 grid into a chevron with a tail", grid, chev, 6)


if __name__ == "__main__":
    main()
