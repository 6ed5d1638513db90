#!/usr/bin/python3
"""The live page against a scripted stream, without DDS (tests/station/station_test.sh serve).

Usage: page_stream.py PAGE.html CASE         CASE: passed | failed | refining
Serves PAGE.html at / and, at /ws, one snapshot as `apiary-station serve` sends it (docs/live-view.md)
with a job that the test knows all about; prints "serving http://127.0.0.1:PORT/" and serves
until killed (or 120 s). `check` reads Chromium's DOM dump and checks what the page says:

    page_stream.py check CASE DOM.html

- passed: a job that optimised to 20,000 evaluations, was done (certificate passed), revised
  twice and completed: its later statuses carry no evaluations and a revision's J, and the page
  must still show the search's 20,000 evaluations and the certified plan's figures, labelled;
  three UAVs whose pair distances are known (min 7 km, max 21.19 km at the end); 40 events and
  7 reports the station did not keep: all 40 in the list, the 7 counted.
- failed: a job whose plan failed its certificate: NOT CERTIFIED with the reason, and never
  "certified", "passed" or "feasible" about it.
- refining: a job past its search, refining its starts: the planner's statuses then carry the
  search's evaluations and no J (0); the page shows the search's 20,000 and its last best J.
"""
import base64
import hashlib
import html
import json
import re
import socket
import sys
import threading
import time

T0 = 1_800_000_000_000_000_000  # t_recv_ns of the first record


def status(job, phase, seq, **kw):
    s = {"job_id": job, "phase": phase, "revision": 0, "revision_wall_s": 0.0,
         "manoeuvre_end_sim_time_s": 0.0, "lost_uavs": [], "other_planner": "",
         "uav_ids": [1, 2, 3], "cycle": 0, "evaluations": 0, "evaluations_per_s": 0.0,
         "workers": 1, "best_j": 0.0, "best_j1": 0.0, "best_j2": 0.0, "best_j3": 0.0,
         "best_t_s": 0.0, "formation_error_m": 0.0, "rejected_samples": 0, "resent_chunks": 0,
         "certificate_passed": False, "certified_error_m": 0.0, "certified_min_pair_m": 0.0,
         "certified_max_pair_m": 0.0, "search_t_s": 0.0, "message": ""}
    s.update(kw)
    return {"record": "sample", "t_recv_ns": T0 + seq, "topic": "rt/apiary/planner/status",
            "type": "PlannerStatus_", "sample": s}


def plan(job, uav, seq, passed):
    p = {"uav_id": uav, "job_id": job, "plan_id": job, "revision": 1, "start_sim_time_s": 20.0,
         "start_unix_time_s": 1.8e9, "time_scale": 1.0, "dt_p_s": 8.0,
         "thrust_n": [1000.0] * 10, "load_factor": [1.0] * 10, "roll_rad": [0.0] * 10,
         "centre_uav_id": 2, "target_offset_x_m": 0.0, "target_offset_y_m": 0.0,
         "target_offset_z_m": 0.0, "d_safe_m": 5000.0, "d_comm_m": 30000.0,
         "predicted_x_m": 0.0, "predicted_y_m": 0.0, "predicted_z_m": 0.0,
         "predicted_v_mps": 200.0, "predicted_gamma_rad": 0.0, "predicted_chi_rad": 0.0,
         "certificate_passed": passed, "certified_terminal_error_m": 0.0037 if passed else 24760.0,
         "planned_terminal_error_m": 0.001, "certified_min_pair_m": 5100.0,
         "certified_max_pair_m": 13400.0, "formation_tolerance_m": 1.0}
    r = {"record": "sample", "t_recv_ns": T0 + seq, "topic": f"rt/apiary/uav{uav}/plan",
         "type": "ControlPlan_", "sample": p}
    if not passed:  # as the tap flags it (apiary::dds::CheckPlan)
        r["flags"] = [f"plan {job} for UAV {uav}: certificate_passed = false: the planner's "
                      "certificate failed (certified terminal error 24760 m), a failed plan is "
                      "never flown"]
    return r


def state(uav, t, x, y, seq):
    return {"record": "sample", "t_recv_ns": T0 + seq, "topic": f"rt/apiary/uav{uav}/state",
            "type": "UavState_", "sample": {"uav_id": uav, "seq": seq, "sim_time_s": t, "x_m": x,
                                           "y_m": y, "z_m": -2000.0, "v_mps": 200.0,
                                           "gamma_rad": 0.0, "chi_rad": 0.0, "plan_id": 0,
                                           "phase": 0}}


def report(uav, kind, seq):
    return {"record": "sample", "t_recv_ns": T0 + seq, "topic": f"rt/apiary/uav{uav}/report",
            "type": "AgentReport_", "sample": {"uav_id": uav, "plan_id": 11, "sim_time_s": 100.0,
                                              "kind": kind, "other_uav_id": 0, "distance_m": 0.0,
                                              "formation_error_m": 0.5, "breaches": 0,
                                              "detail": ""}}


def snapshot(case):
    header = {"record": "header", "t_recv_ns": T0, "format": "apiary-recording", "version": 1,
              "domain": 0, "uav_ids": [1, 2, 3], "topics": [],
              "scenario": {"name": "test", "d_safe_m": 5000.0, "d_comm_m": 30000.0,
                           "formation_tolerance_m": 1.0, "centre_uav_id": 2, "uavs": []},
              "schema": {}}
    recs, seq = [], 1
    job = {"passed": 11, "failed": 12, "refining": 13}[case]
    recs.append(status(job, 1, seq, message="waiting for the states of UAVs 1, 2, 3"))
    for k, e in enumerate((5000, 10000, 20000)):
        seq += 1
        recs.append(status(job, 2, seq, evaluations=e, best_j=1e5 / (k + 1), message="optimising"))
    for uav in (1, 2, 3):
        seq += 1
        recs.append(plan(job, uav, seq, case == "passed"))
    if case == "refining":
        seq += 1
        recs.append(status(job, 2, seq, evaluations=20000, best_j=0.0,
                           message="optimising: refinement and certificates, 0 of 1 starts done"))
    elif case == "passed":
        cert = dict(certificate_passed=True, certified_min_pair_m=5100.0,
                    certified_max_pair_m=13400.0, search_t_s=82.0)
        recs.append(status(job, 3, seq + 1, revision=1, evaluations=20000, best_j=80.03,
                           best_t_s=80.99, certified_error_m=0.0037,
                           manoeuvre_end_sim_time_s=100.99,
                           message=f"plan {job} published, certificate passed; workers used: w1",
                           **cert))
        for rev in (2, 3):
            recs.append(status(job, 5, seq + rev, revision=rev, best_j=12.5, best_t_s=40.0,
                               certified_error_m=0.002, manoeuvre_end_sim_time_s=100.99,
                               message=f"revision {rev} published from t = {20 + 10 * rev} s, "
                               "certificate passed", **cert))
        recs.append(status(job, 6, seq + 4, revision=3, best_j=12.5, best_t_s=40.0,
                           certified_error_m=0.002, manoeuvre_end_sim_time_s=100.99,
                           message=f"manoeuvre of job {job} complete at t = 100.99 s: 3 revisions "
                           "(0 skipped), slowest 0.2 s", **cert))
        seq += 5
        # Three UAVs: 1 still at the origin, 2 flying away along x from 6 km, 3 at 20 km on y.
        for t in range(11):
            for uav, x, y in ((1, 0.0, 0.0), (2, 6000.0 + 100.0 * t, 0.0), (3, 0.0, 20000.0)):
                seq += 1
                recs.append(state(uav, float(t), x, y, seq))
        for k in range(34):  # 34 reports of arrivals: events (with the 6 planner messages: 40)
            seq += 1
            recs.append(report(1 + k % 3, 4, seq))
    else:
        recs.append(status(job, 4, seq + 1, revision=1, evaluations=20000, best_j=14812.7,
                           best_t_s=71.45, certified_error_m=24760.0, certified_min_pair_m=5100.0,
                           certified_max_pair_m=13400.0, search_t_s=71.0,
                           message=f"plan {job} FAILED its certificate: terminal formation error "
                           "2.476e+04 m (tolerance 1 m)"))
    omitted = {"optimising_statuses": 0, "other_statuses": 0, "reports": 7 if case == "passed" else 0,
               "notes": 0, "states": 0, "planned_tracks": 0}
    return {"kind": "snapshot", "header": header, "station": {"silent": False, "since_s": None,
                                                              "hint": ""},
            "omitted": omitted, "records": recs}


def frame(text):
    data = text.encode()
    n = len(data)
    if n < 126:
        head = bytes([0x81, n])
    elif n < 65536:
        head = bytes([0x81, 126]) + n.to_bytes(2, "big")
    else:
        head = bytes([0x81, 127]) + n.to_bytes(8, "big")
    return head + data


def serve_client(c, page, case):
    try:
        c.settimeout(30)
        req = b""
        while b"\r\n\r\n" not in req:
            chunk = c.recv(4096)
            if not chunk:
                return
            req += chunk
        lines = req.decode("latin-1").split("\r\n")
        path = lines[0].split(" ")[1]
        headers = {k.strip().lower(): v.strip() for k, v in
                   (l.split(":", 1) for l in lines[1:] if ":" in l)}
        if path == "/ws" and "sec-websocket-key" in headers:
            accept = base64.b64encode(hashlib.sha1(
                (headers["sec-websocket-key"] + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11").encode()
            ).digest()).decode()
            c.sendall(("HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\n"
                       "Connection: Upgrade\r\nSec-WebSocket-Accept: " + accept + "\r\n\r\n").encode())
            c.sendall(frame(json.dumps(snapshot(case))))
            c.settimeout(None)
            while c.recv(4096):  # whatever the page sends is ignored, until it leaves
                pass
        elif path in ("/", "/index.html"):
            body = page
            c.sendall(("HTTP/1.1 200 OK\r\nContent-Type: text/html; charset=utf-8\r\n"
                       f"Content-Length: {len(body)}\r\nConnection: close\r\n\r\n").encode() + body)
        else:
            c.sendall(b"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
    except OSError:
        pass
    finally:
        c.close()


def serve(page_file, case):
    page = open(page_file, "rb").read()
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", 0))
    s.listen(16)
    print(f"serving http://127.0.0.1:{s.getsockname()[1]}/", flush=True)
    s.settimeout(1)
    t_end = time.time() + 120
    while time.time() < t_end:
        try:
            c, _ = s.accept()
        except socket.timeout:
            continue
        threading.Thread(target=serve_client, args=(c, page, case), daemon=True).start()


def text_of(dom, el_id):
    m = re.search(r'id="' + re.escape(el_id) + r'"[^>]*>([^<]*)<', dom)
    assert m, f"no #{el_id} in the page"
    return html.unescape(m.group(1))


def check(case, dom_file):
    dom = open(dom_file, encoding="utf-8").read()
    t = lambda i: text_of(dom, i)
    shown = {i: t(i) for i in ("phase", "evaluations-label", "evaluations", "best-j-label",
                               "best-j", "certificate", "plan-figures", "pair-min", "pair-max",
                               "pair-limits", "event-count", "events-hidden")}
    print(f"the page says ({case}): " + "; ".join(f"{k} = {v!r}" for k, v in shown.items()))
    if case == "refining":
        assert shown["phase"] == "optimising", shown["phase"]
        assert shown["evaluations-label"] == "evaluations (search, so far)", shown
        assert shown["evaluations"] == "20000", shown
        assert shown["best-j-label"] == "best J (search model, so far)", shown
        assert shown["best-j"] == "3.333e+4", shown  # the last J the search sent, not the 0
        assert shown["certificate"] == "pending", shown
    elif case == "passed":
        assert shown["phase"] == "complete", shown["phase"]
        assert shown["evaluations"] == "20000", "the search's evaluations after completion"
        assert shown["evaluations-label"] == "evaluations (search, finished)", shown
        assert shown["best-j-label"] == "J (certified plan, revision 3)", shown
        assert shown["best-j"] == "12.50", shown["best-j"]
        assert shown["certificate"] == "passed", shown
        assert "revision 3" in shown["plan-figures"] and "terminal error 2.00 mm" in shown["plan-figures"], shown
        assert "pair distances 5.100 km to 13.40 km" in shown["plan-figures"], shown
        assert shown["pair-min"] == "7.000 km" and shown["pair-max"] == "21.19 km", shown
        assert shown["pair-limits"] == "d_safe 5.000 km, d_comm 30.00 km", shown
        events = t("events").split("\n")
        assert shown["event-count"] == "40" and len(events) == 40, (shown["event-count"], len(events))
        assert events[0].startswith("planner: waiting-for-states"), events[0]
        assert events[-1] == "UAV 1: arrived, error 0.50 m", events[-1]
        assert "up to 7 older ones the station did not keep" in shown["events-hidden"], shown
    else:
        assert shown["phase"] == "failed", shown["phase"]
        assert shown["certificate"] == "NOT CERTIFIED", shown
        assert "terminal formation error 2.476e+04 m (tolerance 1 m)" in shown["plan-figures"], shown
        assert shown["best-j-label"] == "J (plan NOT CERTIFIED)", shown
        assert shown["evaluations"] == "20000", shown
        bars = " ".join(html.unescape(re.sub(r"<[^>]*>", " ", m))
                        for m in re.findall(r'<div class="line" id="bar2?">(.*?)</div>', dom, re.S))
        assert "NOT CERTIFIED" in bars, bars
        for word in ("certified", "passed", "feasible"):
            assert word not in bars, f"the page says '{word}' about a failed plan: {bars}"
        assert shown["events-hidden"] == "(all shown)", shown
    print(f"page ({case}): OK")


if __name__ == "__main__":
    if sys.argv[1] == "check":
        try:
            check(sys.argv[2], sys.argv[3])
        except AssertionError as e:
            print(f"page ({sys.argv[2]}): {e}")
            sys.exit(1)
    else:
        serve(sys.argv[1], sys.argv[2])
