#!/usr/bin/env python3
"""Pass rates of the default pipeline on formations nobody tuned for (tests/formations/,
scripts/make_formations.py): every file, seeds 1..S, `apiary plan` with its defaults
(--construct auto) and, for N <= 10, with --construct off (the searches only: what auto did
before it fell back to construction). Prints a Markdown table (docs/results.md, "Formations
nobody tuned for"). Usage: scripts/formation_results.py [--seeds 3] [--build build]"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")


def run(apiary, scenario, seed, construct, out):
    t0 = time.monotonic()
    p = subprocess.run([apiary, "plan", "--scenario", scenario, "--seed", str(seed),
                        "--threads", "2", "--progress", "never", "--construct", construct,
                        "--output", out], capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode not in (0, 3):
        raise SystemExit(f"{scenario} seed {seed}: exit {p.returncode}: {p.stderr.strip()}")
    plan = json.load(open(out))
    c = plan["certificate"]
    return {"passed": c["passed"], "exit": p.returncode, "T": plan["objective"]["T"],
            "err": c["max_terminal_error_m"], "wall": wall,
            "second": plan["run"].get("second_try", False)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--auto-only", action="store_true", help="skip the --construct off rows")
    a = ap.parse_args()
    apiary = os.path.join(a.build, "bin", "apiary")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for f in sorted(glob.glob(os.path.join(ROOT, "tests", "formations", "*.yaml"))):
            name = os.path.splitext(os.path.basename(f))[0]
            n = sum(1 for line in open(f) if line.strip().startswith("- {id:"))
            modes = ["auto"] + (["off"] if n <= 10 and not a.auto_only else [])
            for mode in modes:
                rs = [run(apiary, f, s, mode, os.path.join(tmp, "p.json"))
                      for s in range(1, a.seeds + 1)]
                ok = [r for r in rs if r["passed"]]
                rows.append((name, n, mode, rs, ok))
    print("| formation | N | --construct | certified | exit codes | T median (certified) | "
          "worst error median | second try used | wall median (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, n, mode, rs, ok in rows:
        t = f"{statistics.median(r['T'] for r in ok):.2f} s" if ok else "-"
        print(f"| {name} | {n} | {mode} | {len(ok)} / {len(rs)} | "
              f"{','.join(str(r['exit']) for r in rs)} | {t} | "
              f"{statistics.median(r['err'] for r in rs):.3g} m | "
              f"{sum(r['second'] for r in rs)} | "
              f"{statistics.median(r['wall'] for r in rs):.1f} |")


if __name__ == "__main__":
    main()
