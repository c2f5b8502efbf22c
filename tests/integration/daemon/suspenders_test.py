"""Suspenders end to end: a scheduled temperature excursion, then a gyro link loss, on the sim
station, each in the middle of clause7/position-deviation.yaml (12 runs of about 70 s of
station time, one reading each). The session must go to `suspended` with the right condition,
visible in `status --json` while it lasts, resume by itself once the condition has held for
the settle time, and finish with every reading exactly once.

The expected moments are worked out here from the simulator's laboratory model (config/sim.yaml:
20.0 degC + 0.05 degC/h drift + a 0.1 degC swing of period 14400 s; the excursion a trapezoid,
sim/physics environment_model.cpp) and from the limits of clause 6.2 (band 19..21 degC,
hysteresis 0.2 degC), not read back from the daemon.

usage: suspenders_test.py BUILD_DIR SOURCE_DIR"""

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon  # noqa: E402

PROCEDURE = "clause7/position-deviation"
RUNS = READINGS = 12  # twelve stops, one sample each
SETTLE_S = 60.0
POLL_S = 5.0
# The excursion ramps 2 degC in 60 s: 12 degC/h over the 600 s drift window, which would trip
# the drift suspender too (1 degC/h). This test watches the temperature band alone, so the
# drift limit is raised out of the way (its own logic is unit-tested).
SUSPENDERS = {"settle_s": SETTLE_S, "poll_s": POLL_S, "max_drift_c_h": 50.0}
SPEED = 200
LINK_SETTLE_S = 1.0  # the default link_settle_s
FAULT_AT_S = 200.0  # during run 3 or 4 (70 s runs)
# A poll can be up to poll_s late, plus one interrupt slice of the runner (1 s), plus the
# moment the table takes to stop before the event is written: 10 s of station time at most.
SLACK_S = POLL_S + 1.0 + 4.0


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def lab_temperature(t, start, delta=2.0, ramp=60.0, hold=600.0):
    v = 20.0 + 0.05 * t / 3600.0 + 0.1 * math.sin(2.0 * math.pi * t / 14400.0)
    x = t - start
    if x > 0:
        up = min(1.0, x / ramp)
        after = x - ramp - hold
        down = 1.0 if after <= 0 else max(0.0, 1.0 - after / ramp)
        v += delta * min(up, down)
    return v


def first_time(pred, t0, t1, step=0.01):
    t = t0
    while t < t1:
        if pred(t):
            return t
        t += step
    raise AssertionError("no such moment")


def watch_suspension(d, session, condition):
    """Polls until the session is suspended, returns that status; then until it runs again."""
    s = d.wait_for(session, lambda s: s["state"] == "suspended", f"suspended ({condition})", 30)
    check([x["condition"] for x in s["suspenders"]] == [condition],
          f"suspenders while suspended: {s['suspenders']}")
    seen = s
    # The CLI sees it while it lasts, and the session resumes by itself.
    human = d.cli("status", session).stdout
    d.wait_for(session, lambda s: s["state"] in ("running", "finished"), "the self-resume", 30)
    return seen, human


def finish_and_check(d, session):
    r = d.cli("watch", session, timeout=60)
    check(r.returncode == 0, f"watch exited {r.returncode}: {r.stdout[-500:]}")
    rows = d.readings(session)
    check([i for i, _ in rows] == list(range(READINGS)), f"readings {rows}")
    check(len({k for _, k in rows}) == RUNS, f"run keys {rows}")


def redone_run(d, session, suspend_reason):
    # "... (run k/12 is redone)": that run started twice, every other run once.
    k = int(suspend_reason.rsplit("(run ", 1)[1].split("/")[0])
    steps = [e["reason"] for e in d.events(session, "step")]
    for i in range(1, RUNS + 1):
        n = sum(1 for r in steps if r.startswith(f"run {i}/{RUNS} "))
        check(n == (2 if i == k else 1), f"run {i} started {n} times (run {k} redone): {steps}")
    return k


def test_temperature(build, source):
    extra = ("  run_scoped: true\n"
             f"  faults: {{ temperature_excursion: {{ start_s: {FAULT_AT_S}, delta_c: 2.0, "
             "ramp_s: 60, hold_s: 600 } }\n")
    # Trips above 21.0 degC; clears at or below 21.0 - 0.2 = 20.8 degC.
    trip_at = first_time(lambda t: lab_temperature(t, FAULT_AT_S) > 21.0, FAULT_AT_S, 400)
    clear_at = first_time(lambda t: lab_temperature(t, FAULT_AT_S) <= 20.8, trip_at + 600, 1200)
    resume_at = clear_at + SETTLE_S
    d = Daemon(build, source, station_extra=extra, speed=SPEED, suspenders=SUSPENDERS)
    try:
        d.start()
        session = d.start_session(PROCEDURE)
        s, human = watch_suspension(d, session, "temperature")
        t = s["suspenders"][0]
        check(trip_at <= t["since_s"] <= trip_at + SLACK_S,
              f"tripped at {t['since_s']} s, expected {trip_at:.1f}..{trip_at + SLACK_S:.1f}")
        check("outside 19.0 to 21.0 degC" in t["reason"], f"reason {t['reason']}")
        # About 3.6 s of wall time suspended at this pace: the CLI's status sees it.
        check("suspended  temperature: temperature 2" in human, f"human status {human}")
        finish_and_check(d, session)
        sus = d.events(session, "suspend")
        res = d.events(session, "resume")
        check(len(sus) == 1 and len(res) == 1, f"suspend {sus} resume {res}")
        check(sus[0]["reason"].startswith("temperature: temperature 2")
              and "is redone" in sus[0]["reason"], f"suspend reason {sus[0]['reason']}")
        check(trip_at <= sus[0]["station_time_s"] <= trip_at + SLACK_S,
              f"suspend event at {sus[0]['station_time_s']}, expected about {trip_at:.1f}")
        check(f"conditions held for {int(SETTLE_S)} s" in res[0]["reason"],
              f"resume reason {res[0]['reason']}")
        check(resume_at <= res[0]["station_time_s"] <= resume_at + SLACK_S,
              f"resumed at {res[0]['station_time_s']} s, expected {resume_at:.1f}.."
              f"{resume_at + SLACK_S:.1f} (cleared {clear_at:.1f} + settle {SETTLE_S})")
        k = redone_run(d, session, sus[0]["reason"])
        check(f"resuming at run {k}/{RUNS}" in res[0]["reason"], f"resume {res[0]['reason']}")
        print(f"temperature: suspended at {sus[0]['station_time_s']:.1f} s (limit crossed "
              f"{trip_at:.1f} s), resumed at {res[0]['station_time_s']:.1f} s (expected "
              f"{resume_at:.1f} s), run {k} redone, {READINGS} readings once")
    finally:
        d.close()


def test_link_loss(build, source):
    duration = 120.0
    extra = ("  run_scoped: true\n"
             f"  faults: {{ link_loss: [ {{ device: gyro, start_s: {FAULT_AT_S}, "
             f"duration_s: {duration} }} ] }}\n")
    back_at = FAULT_AT_S + duration  # the first reconnection from then on succeeds
    d = Daemon(build, source, station_extra=extra, speed=SPEED, suspenders=SUSPENDERS)
    try:
        d.start()
        session = d.start_session(PROCEDURE)
        s, human = watch_suspension(d, session, "link")
        t = s["suspenders"][0]
        check(FAULT_AT_S <= t["since_s"] < back_at, f"link lost at {t['since_s']} s")
        check("gyro" in t["reason"] and "link lost" in t["reason"], f"reason {t['reason']}")
        # The devices' statistics in status (issue 10): every device by role, the lost gyro
        # with its last error, in the JSON and in the text an operator reads.
        devices = {x["role"]: x for x in s["devices"]}
        check(sorted(devices) == ["environment", "gyro", "trigger", "turntable"],
              f"devices in status: {s['devices']}")
        gyro = devices["gyro"]
        check("link lost" in gyro["last_error"], f"the gyro's last error: {gyro}")
        check(devices["turntable"]["requests"] > 0, f"the turntable: {devices['turntable']}")
        for key in ("requests", "errors", "timeouts", "retries", "reconnects", "frames_lost"):
            check(isinstance(gyro[key], int), f"the gyro's {key}: {gyro}")
        lines = [l for l in human.splitlines() if " gyro gyro (" in l]
        check(len(lines) == 1 and "last error: gyro: link lost" in lines[0],
              f"status text: {human}")
        finish_and_check(d, session)
        # In the journal, per run (gyrocal show): the redone run's gyro carries the loss, and
        # the totals cover every committed run of every device.
        shown = d.json("show", session)
        totals = {x["role"]: x for x in shown["devices"]}
        check(all(totals[r]["runs"] == RUNS for r in ("turntable", "gyro", "trigger")),
              f"device totals: {shown['devices']}")
        lost = [r for r in shown["device_runs"]
                if r["role"] == "gyro" and "link lost" in r["last_error"]]
        check(len(lost) == 1, f"the runs with device trouble: {shown['device_runs']}")
        text = d.cli("show", session).stdout
        check(f"device      gyro gyro over {RUNS} runs: requests " in text, f"show: {text}")
        sus = d.events(session, "suspend")
        res = d.events(session, "resume")
        check(len(sus) == 1 and len(res) == 1, f"suspend {sus} resume {res}")
        check(sus[0]["reason"].startswith("link: ") and "link lost" in sus[0]["reason"],
              f"suspend reason {sus[0]['reason']}")
        # A link is its own cause (issue 24.2): back and answering, then its own settle
        # (link_settle_s, default 1 s), not the laboratory's settle_s.
        check(back_at + LINK_SETTLE_S <= res[0]["station_time_s"] <= back_at + LINK_SETTLE_S + 2.0,
              f"resumed at {res[0]['station_time_s']} s, expected "
              f"{back_at + LINK_SETTLE_S:.0f}..{back_at + LINK_SETTLE_S + 2.0:.0f}")
        k = redone_run(d, session, sus[0]["reason"])
        print(f"link loss: suspended at {sus[0]['station_time_s']:.1f} s, resumed at "
              f"{res[0]['station_time_s']:.1f} s (link back {back_at:.0f} s + link settle "
              f"{LINK_SETTLE_S:.0f} s), run {k} redone, {READINGS} readings once")
    finally:
        d.close()


def main():
    build, source = sys.argv[1], sys.argv[2]
    t0 = time.time()
    test_temperature(build, source)
    test_link_loss(build, source)
    print(f"suspenders: ok in {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
