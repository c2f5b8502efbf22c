"""The unattended night (issue 24 items 1, 2, 3), end to end through gyrocald on the sim station.

excursion: the clause 7 opening (the mount prompt, then 7.3 zero stability: a 1 h warm-up and
  15 Bs readings 5 min apart) with a temperature excursion during the Bs readings. The session
  waits at the prompt as `waiting` (status, list, the HTTP API); during the warm-up two status
  reads 60 s of station time apart show rising progress and a falling ETA; the excursion
  suspends the session once, it resumes once, the Bs run is redone without asking the mount
  prompt again and without a second warm-up: exactly one `prompt` event and one warm-up.
link: the turntable's link dead for 10 s of station time: exactly one suspend and one resume,
  the resume within 2 s of the link's return (the sim's schedule), none while it is down.

The expected moments come from the schedule written here (the excursion's start, the link's
outage) and the suspenders' limits, not from the daemon.

usage: night_test.py BUILD_DIR SOURCE_DIR"""

import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon  # noqa: E402
from http_test import Console  # noqa: E402

MOUNT = ("Mount the instrument on the table face by its chuck (sensitive plane parallel to "
         "the table), power it on and confirm")
# The clause 7 campaign's opening (procedures/clause7/full.yaml): its prompt, then 7.3.
NIGHT_BS = f"""procedure: night-bs
spec_clause: "7"
title: The mount prompt, then zero stability
requires: {{ axis: up }}
steps:
  - prompt: "{MOUNT}"
  - include: zero-stability.yaml
analysis:
  items: [Bs]
"""
WARM_UP_S = 3600.0
EXCURSION_AT_S = 4500.0  # after the warm-up (3600 s) and a few Bs readings
SETTLE_S = 60.0
SUSPENDERS = {"settle_s": SETTLE_S, "poll_s": 5.0, "max_drift_c_h": 50.0,
              "link_settle_s": 1.0, "link_poll_s": 0.5}


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def sessions_of(listing):
    if isinstance(listing, dict):
        for key in ("sessions", "live"):
            if key in listing:
                return listing[key]
    return listing


def test_excursion(build, source):
    extra = ("  run_scoped: true\n"
             f"  faults: {{ temperature_excursion: {{ start_s: {EXCURSION_AT_S}, delta_c: 2.0, "
             "ramp_s: 60, hold_s: 600 } }\n")
    d = Daemon(build, source, station_extra=extra, speed=400, suspenders=SUSPENDERS,
               extra_procedures={"clause7/night-bs.yaml": NIGHT_BS},
               extra_config="http: { listen: '127.0.0.1:0' }\n")
    try:
        d.start()
        web = Console(d.http_port())
        view = d.create_token("wall", "view")
        session = d.start_session("clause7/night-bs")
        # ---- at the prompt: `waiting` everywhere ----
        s = d.wait_for(session, lambda s: s["prompt"] is not None, "the mount prompt", 60)
        check(s["state"] == "waiting", f"status at the prompt: {s['state']}")
        listed = [x for x in sessions_of(d.json("list")) if x["id"] == session]
        check(listed and listed[0]["state"] == "waiting", f"list at the prompt: {listed}")
        status, body = web.json("GET", "/api/v1/sessions", view)
        api = [x for x in sessions_of(body) if x.get("id") == session]
        check(status == 200 and api and api[0]["state"] == "waiting",
              f"API at the prompt: {status} {json.dumps(body)[:400]}")
        status, headers, metrics = web.call("GET", "/metrics", view)
        line = [l for l in metrics.decode().splitlines()
                if l.startswith("gyrocal_session_state{") and 'state="waiting"' in l]
        check(line and line[0].endswith(" 1"), f"metrics at the prompt: {line}")
        check(s["suspended"] is False, f"suspended at the prompt: {s}")
        d.cli("confirm", session)
        # ---- the warm-up advances on the station clock ----
        a = d.wait_for(session, lambda s: s["step"].startswith("warm-up dwell 3600 s")
                       and s["elapsed_s"] > 100, "the warm-up", 60)
        check(a["state"] == "running", f"state in the warm-up: {a['state']}")
        b = d.wait_for(session, lambda s: s["elapsed_s"] >= a["elapsed_s"] + 60.0,
                       "60 s of station time", 60)
        check(b["step"].startswith("warm-up dwell 3600 s"), f"step 60 s later: {b['step']}")
        check(b["progress_pct"] > a["progress_pct"], f"progress {a['progress_pct']} -> "
              f"{b['progress_pct']}")
        check(b["eta_s"] < a["eta_s"], f"ETA {a['eta_s']} -> {b['eta_s']}")
        # About 60 s of the dwell went by: the ETA fell by about that (the station's pace
        # between two status reads; never more than the station time that passed).
        fell = a["eta_s"] - b["eta_s"]
        passed = b["elapsed_s"] - a["elapsed_s"]
        check(passed - 2.0 <= fell <= passed + 2.0, f"ETA fell {fell} s in {passed} s")
        check("min left" in a["step"], f"the warm-up's step: {a['step']}")
        # ---- the excursion: suspended with its reason, the field agreeing ----
        s = d.wait_for(session, lambda s: s["state"] == "suspended", "the suspension", 120)
        check(s["suspended"] is True and s["suspenders"], f"suspended status: {s}")
        r = d.cli("watch", session, timeout=180)
        check(r.returncode == 0, f"watch exited {r.returncode}: {r.stdout[-500:]}")
        prompts = d.events(session, "prompt")
        check(len(prompts) == 1 and MOUNT in prompts[0]["reason"], f"prompt events {prompts}")
        steps = [e["reason"] for e in d.events(session, "step")]
        warm = [x for x in steps if x.startswith("warm-up: dwell")]
        skipped = [x for x in steps if x.startswith("warm-up skipped")]
        check(len(warm) == 1 and len(skipped) == 1, f"warm-ups {warm}, skipped {skipped}")
        confirms = [e["reason"] for e in d.events(session, "confirm")]
        check(len(confirms) == 2 and confirms[1].startswith("skipped:") and MOUNT in confirms[1],
              f"confirm events {confirms}")
        sus = d.events(session, "suspend")
        res = d.events(session, "resume")
        check(len(sus) == 1 and len(res) == 1, f"suspend {sus} resume {res}")
        for e in sus:
            check(not e["reason"].startswith(" (") and e["reason"].split(" (run")[0].strip(),
                  f"a suspend without a reason: {e}")
        check(sus[0]["station_time_s"] >= EXCURSION_AT_S, f"suspended at {sus[0]}")
        rows = d.readings(session)
        check([i for i, _ in rows] == list(range(15)), f"readings {rows}")
        print(f"excursion: 1 prompt, 1 warm-up (1 skipped), suspended at "
              f"{sus[0]['station_time_s']:.0f} s, resumed at {res[0]['station_time_s']:.0f} s; "
              f"warm-up status {a['progress_pct']:.2f}% -> {b['progress_pct']:.2f}%, ETA "
              f"{a['eta_s']:.0f} -> {b['eta_s']:.0f} s over {passed:.0f} s")
    finally:
        d.close()


def test_link(build, source):
    # Run 1 ends its 60 s rest at about 65 s (a 30 deg stop, a 2 s settle, a 1 s reading); the
    # table is asked nothing during a rest, so the outage spans run 2's start, where it is.
    down_at, duration = 60.0, 10.0
    back_at = down_at + duration
    extra = ("  run_scoped: true\n"
             f"  faults: {{ link_loss: [ {{ device: turntable, start_s: {down_at}, "
             f"duration_s: {duration} }} ] }}\n")
    d = Daemon(build, source, station_extra=extra, speed=100, suspenders=SUSPENDERS)
    try:
        d.start()
        session = d.start_session("clause7/position-deviation")
        r = d.cli("watch", session, timeout=180)
        check(r.returncode == 0, f"watch exited {r.returncode}: {r.stdout[-500:]}")
        sus = d.events(session, "suspend")
        res = d.events(session, "resume")
        check(len(sus) == 1 and len(res) == 1, f"suspend {sus} resume {res}")
        check(sus[0]["reason"].startswith("link: "), f"suspend reason {sus[0]['reason']}")
        t_sus, t_res = sus[0]["station_time_s"], res[0]["station_time_s"]
        check(down_at <= t_sus < back_at, f"suspended at {t_sus}, the link down {down_at}")
        check(back_at <= t_res <= back_at + 2.0,
              f"resumed at {t_res}, the link back at {back_at} (within 2 s)")
        check("the link is back" in res[0]["reason"], f"resume reason {res[0]['reason']}")
        rows = d.readings(session)
        check([i for i, _ in rows] == list(range(12)), f"readings {rows}")
        print(f"link: suspended at {t_sus:.1f} s, resumed at {t_res:.1f} s "
              f"(link back {back_at:.0f} s)")
    finally:
        d.close()


def main():
    build, source = sys.argv[1], sys.argv[2]
    only = sys.argv[3] if len(sys.argv) > 3 else None
    t0 = time.time()
    if only in (None, "excursion"):
        test_excursion(build, source)
    if only in (None, "link"):
        test_link(build, source)
    print(f"night: ok in {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
