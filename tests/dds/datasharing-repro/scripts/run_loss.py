#!/usr/bin/env python3
"""Loss experiment driver: N uav_pub processes + 1 state_sub on one host, one scenario per run.

  run_loss.py --ds auto|off --scenario S --runs K [--npub 5] [--domain 50] [--secs 4]
              [--deadline 3] [--out results.jsonl] [--transport shm|udp]

Scenarios:
  subfirst  sub starts, 0.5 s later all publishers are started back to back
  pubfirst  publishers start back to back, sub 1.5 s later
  kill      subfirst, then at +2 s publisher 3 gets SIGKILL and is restarted at once
  subkill   subfirst, then at +2 s the sub gets SIGKILL and is restarted at once
  agents    subfirst, and every publisher also reads all the other UAVs' topics (as agents do)
  agents_pubfirst  agents, but the publishers start first and the sub 1.5 s later
  mixed     cycles through the six above, one per run

Per publisher incarnation and run it records: samples the (final) subscriber received from it,
samples the publisher wrote, the first sequence number received, the delay from
max(writer created, sub ready) to the first sample, whether any sample arrived within
--deadline s ("never" if none at all), and how many DataWriter::write() calls returned false
(write_fail) with the sequence number after which the first one failed. One JSON line per run goes to --out.
"""
import argparse, json, os, re, signal, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
BUILD = os.path.join(os.path.dirname(HERE), "build")
SCEN = ["subfirst", "pubfirst", "kill", "subkill", "agents", "agents_pubfirst"]

def kv(line):
    return dict(re.findall(r"(\w+)=(\S+)", line))

def parse(path):
    out = []
    with open(path) as f:
        for line in f:
            out.append((line.split(" ", 1)[0], kv(line)))
    return out

def shm_set():
    return set(os.listdir("/dev/shm"))

def one_run(a, scenario, rundir):
    os.makedirs(rundir, exist_ok=True)
    procs = {}
    def start(name, argv):
        f = open(os.path.join(rundir, name + ".log"), "w")
        p = subprocess.Popen(argv, stdout=f, stderr=subprocess.STDOUT)
        procs[name] = p
        return p
    common = ["--domain", str(a.domain), "--ds", a.ds, "--transport", a.transport]
    ids = list(range(1, a.npub + 1))
    total = a.secs + 3.0
    def sub(name):
        return start(name, [os.path.join(BUILD, "state_sub"), "--ids", ",".join(map(str, ids)),
                            "--secs", "60"] + common)  # stopped by SIGTERM after the publishers
    def pub(i, name):
        argv = [os.path.join(BUILD, "uav_pub"), "--id", str(i), "--hz", str(10 * i if i <= 5 else 20),
                "--secs", str(total)] + common
        if scenario.startswith("agents"):
            argv += ["--others", ",".join(map(str, ids))]
        if a.wait_match:
            argv += ["--wait-match", str(a.wait_match)]
        return start(name, argv)
    shm0 = shm_set()
    t0 = time.time()
    if scenario in ("pubfirst", "agents_pubfirst"):
        for i in ids: pub(i, "pub%d" % i)
        time.sleep(1.5); sub("sub")
    else:
        sub("sub"); time.sleep(0.5)
        for i in ids: pub(i, "pub%d" % i)
    final_sub = "sub"
    if scenario in ("kill", "subkill"):
        time.sleep(2.0)
        if scenario == "kill":
            procs["pub3"].send_signal(signal.SIGKILL); procs["pub3"].wait()
            pub(3, "pub3b")
        else:
            procs["sub"].send_signal(signal.SIGKILL); procs["sub"].wait()
            sub("subb"); final_sub = "subb"
    shm_mid = shm_set()
    # let publishers run out their --secs, then stop the sub
    deadline = t0 + total + 8
    for n, p in list(procs.items()):
        if n.startswith("pub"):
            try: p.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired: p.kill(); p.wait()
    time.sleep(0.5)
    s = procs[final_sub]
    s.send_signal(signal.SIGTERM)
    try: s.wait(timeout=5)
    except subprocess.TimeoutExpired: s.kill(); s.wait()
    for p in procs.values():
        if p.poll() is None: p.kill(); p.wait()
    shm1 = shm_set()
    # ---- analysis
    subl = parse(os.path.join(rundir, final_sub + ".log"))
    ready = [float(d["t"]) for k, d in subl if k == "SUBREADY"]
    sub_ready = ready[0] if ready else None
    recv = {d["guid"]: d for k, d in subl if k == "SUBWRITER"}
    res = []
    for n in sorted(procs):
        if not n.startswith("pub"): continue
        pl = parse(os.path.join(rundir, n + ".log"))
        w = [d for k, d in pl if k == "PUBWRITER"]
        e = [d for k, d in pl if k == "PUBEND"]
        if not w:
            res.append({"pub": n, "error": "no writer"}); continue
        guid, wt = w[0]["guid"], float(w[0]["t"])
        killed = (scenario == "kill" and n == "pub3")
        sent = int(e[0]["sent"]) if e else None
        wfail = int(e[0]["write_fail"]) if e else None
        ff = [d for k, d in pl if k == "PUBFAIL"]
        r = recv.get(guid)
        got = int(r["n"]) if r else 0
        ref = max(wt, sub_ready) if sub_ready else None
        delay = (float(r["first_t"]) - ref) if (r and ref) else None
        row = {"pub": n, "uav": int(w[0]["id"]), "killed": killed, "sent": sent, "recv": got,
               "first_seq": int(r["first_seq"]) if r else None,
               "gaps": int(r["gaps"]) if r else None, "delay_s": delay,
               "never": got == 0, "write_fail": wfail,
               "first_fail_after_seq": int(ff[0]["after_seq"]) if ff else None, "late": (got == 0) or (delay is not None and delay > a.deadline)}
        if r and sent is not None:
            row["missing_after_first"] = sent - int(r["first_seq"]) + 1 - got
        res.append(row)
    return {"scenario": scenario + ("-wm%d" % a.wait_match if a.wait_match else ""), "ds": a.ds,
            "transport": a.transport + ("-nodu" if a.no_default_unicast else ""), "t0": t0,
            "sub_ready": sub_ready, "pubs": res,
            "shm_new_mid": sorted(x for x in shm_mid - shm0 if "datasharing" in x or x.startswith("fast")),
            "shm_left": sorted(shm1 - shm0)}

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ds", default="auto"); ap.add_argument("--scenario", default="mixed")
    ap.add_argument("--runs", type=int, default=1); ap.add_argument("--start", type=int, default=0)
    ap.add_argument("--npub", type=int, default=5); ap.add_argument("--domain", type=int, default=50)
    ap.add_argument("--secs", type=float, default=3.0); ap.add_argument("--deadline", type=float, default=3.0)
    ap.add_argument("--transport", default="shm")
    ap.add_argument("--wait-match", type=int, default=0,
                    help="publishers write nothing until this many readers matched")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(HERE), "results", "loss.jsonl"))
    ap.add_argument("--no-default-unicast", action="store_true",
                    help="REPRO_NO_DEFAULT_UNICAST=1 for the children (user data really over SHM); "
                         "recorded as transport shm-nodu")
    a = ap.parse_args()
    if a.no_default_unicast:
        os.environ["REPRO_NO_DEFAULT_UNICAST"] = "1"
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    for k in range(a.start, a.start + a.runs):
        sc = SCEN[k % len(SCEN)] if a.scenario == "mixed" else a.scenario
        rundir = os.path.join(os.path.dirname(a.out), "logs", "%s-%s%s-%s%s-%03d" % (a.ds, a.transport, "-nodu" if a.no_default_unicast else "", sc, "-wm%d" % a.wait_match if a.wait_match else "", k))
        r = one_run(a, sc, rundir)
        r["run"] = k
        with open(a.out, "a") as f: f.write(json.dumps(r) + "\n")
        bad = [p for p in r["pubs"] if not p.get("killed") and (p.get("never") or p.get("late") or p.get("error") or p.get("write_fail"))]
        summ = " ".join("%s:%s/%s%s" % (p["pub"], p.get("recv"), p.get("sent"), "(wf=%s)" % p["write_fail"] if p.get("write_fail") else "") for p in r["pubs"])
        print("run %d %s ds=%s: %s %s" % (k, sc, a.ds, summ, "BAD=" + str([p["pub"] for p in bad]) if bad else "ok"), flush=True)

if __name__ == "__main__":
    main()
