#!/usr/bin/env python3
"""Summarise results/*.jsonl written by run_loss.py (re-reading each run's logs in
results/logs/<ds>-<transport>-<scenario>-<run>/ for the subscriber's end time and, for the
earliest records, write() failures).

Per (ds, transport, scenario): runs; publisher incarnations checked (the SIGKILLed one excluded,
and any whose writer existed for less than --deadline s while the subscriber was up: a runner
artefact when the host is overloaded and processes start seconds late); runs with a problem;
incarnations with DataWriter::write() failures (stalled writer); incarnations never heard from;
heard only after > deadline; gaps = samples missing between the first and last one received
(in-stream loss); recv/expected with expected = written - first received seq + 1 (includes tail
samples written after the subscriber had stopped)."""
import json, os, re, sys, collections
DEADLINE = 3.0
HERE = os.path.dirname(os.path.abspath(__file__))
LOGS = os.path.join(os.path.dirname(HERE), "results", "logs")

def logval(path, key, field):
    try:
        for line in open(path):
            if line.startswith(key):
                m = re.search(r"\b%s=(\S+)" % field, line)
                if m: return m.group(1)
    except OSError:
        pass
    return None

files = sys.argv[1:] or [os.path.join(os.path.dirname(HERE), "results", "loss.jsonl")]
agg = collections.OrderedDict()
excluded = 0
for fn in files:
    for line in open(fn):
        r = json.loads(line)
        tr = r.get("transport", "shm")
        d = os.path.join(LOGS, "%s-%s-%s-%03d" % (r["ds"], tr, r["scenario"], r["run"]))
        subname = "subb" if r["scenario"].startswith("subkill") else "sub"
        end = logval(os.path.join(d, subname + ".log"), "SUBEND", "t")
        end = float(end) if end else None
        k = (r["ds"], tr, r["scenario"])
        a = agg.setdefault(k, dict(runs=0, bad_runs=0, inc=0, wf=0, never=0, late=0, gaps=0, recv=0, exp=0))
        a["runs"] += 1
        bad = False
        for p in r["pubs"]:
            if p.get("killed") or p.get("error"): continue
            wt = logval(os.path.join(d, p["pub"] + ".log"), "PUBWRITER", "t")
            if end and wt and end - float(wt) < DEADLINE:
                excluded += 1
                continue
            wf = p.get("write_fail")
            if wf is None:
                v = logval(os.path.join(d, p["pub"] + ".log"), "PUBEND", "write_fail")
                wf = int(v) if v else 0
            a["inc"] += 1
            if wf: a["wf"] += 1; bad = True
            if p["never"]: a["never"] += 1; bad = True
            elif p["late"]: a["late"] += 1; bad = True
            if p.get("gaps"): a["gaps"] += p["gaps"]
            if p.get("recv") and p.get("first_seq") is not None and p.get("sent"):
                a["recv"] += p["recv"]; a["exp"] += p["sent"] - p["first_seq"] + 1
        a["bad_runs"] += bad
print("%-4s %-9s %-16s %4s %8s %5s %10s %5s %4s %5s %s" % ("ds", "transport", "scenario", "runs", "bad_runs", "pubs", "write_fail", "never", "late", "gaps", "recv/expected"))
for (ds, tr, sc), a in agg.items():
    print("%-4s %-9s %-16s %4d %8d %5d %10d %5d %4d %5d %d/%d (%.1f%%)" % (ds, tr, sc, a["runs"], a["bad_runs"], a["inc"], a["wf"], a["never"], a["late"], a["gaps"], a["recv"], a["exp"], 100.0 * a["recv"] / max(1, a["exp"])))
print("(%d publisher incarnations excluded: writer up < %.0f s before the subscriber ended)" % (excluded, DEADLINE))
