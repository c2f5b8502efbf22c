"""The operator's flow through the `gyrocal --socket` CLI only, against the embedded sim station:
start, status (human and --json), deferred and immediate pause, resume, watch to the end, export
and a certificate byte-identical to `gyrocal run`'s, abort, confirm of a prompt, unattended
refusal and busy.

The figures asserted are worked out from the procedure files, not read back from the daemon:
clause7/k-scale-factor.yaml is one `for_each` over six stops (60..360 deg), each iteration one
run with one `sample`, so 6 runs and 6 readings, reading i belonging to run i. One run is a
return move to 0 deg, a zero, a move of at most 2 s + stop / 60 deg/s (3..8 s), a 2 s settle,
a 1 s sample and a 60 s rest: 70 s give or take, its reading about 8..13 s after the run starts,
then about 60 s of rest before the next run.

usage: cli_flow_test.py BUILD_DIR SOURCE_DIR"""

import json
import os
import re
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402

K_SCALE = "clause7/k-scale-factor"
RUNS = 6       # six stops in the for_each
READINGS = 6   # one sample per run
# At 30 station s per real s the 60 s rest after each reading lasts 2 s of wall time: room
# enough for the CLI to land a pause inside it.
SPEED = 30
SESSION_ID = re.compile(r"^sim-\d{8}T\d{6}-[0-9a-f]{4}$")


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def committed(d, session):
    return d.status(session)["readings"]["committed"]


def validate_counts(d):
    r = run([d.gyrocal(), "validate", "--station", os.path.join(d.stations, "sim.yaml"),
             "--procedure", os.path.join(d.source, "procedures", K_SCALE + ".yaml"), "--json"],
            60)
    check(r.returncode == 0, f"validate exited {r.returncode}: {r.stderr}")
    plan = json.loads(r.stdout)
    check(plan["valid"] is True, f"k-scale-factor is not valid: {plan['errors']}")
    check(len(plan["runs"]) == RUNS, f"validate: {len(plan['runs'])} runs, expected {RUNS}")
    check(plan["readings"] == READINGS,
          f"validate: {plan['readings']} readings, expected {READINGS}")
    return [entry["key"] for entry in plan["runs"]]


def test_unattended(d):
    # full.yaml opens with a prompt: an unattended session could never answer it.
    r = d.cli("start", "--station", "sim", "--procedure", "clause7/full", "--instrument-model",
              "FOG-1", "--instrument-serial", "SN42", "--operator", "alice", "--unattended",
              check=False)
    check(r.returncode == 1, f"unattended full.yaml: exit {r.returncode}, expected 1: {r.stderr}")
    check("invalid_state" in r.stderr and "prompt" in r.stderr,
          f"unattended full.yaml refusal does not name the prompt: {r.stderr}")
    check(r.stdout == "", f"a refused start printed a session id: {r.stdout!r}")
    check(d.json("list")["sessions"] == [], "a refused start left a session in the journal")


def test_run_pause_resume_export(d, keys):
    r = d.cli("start", "--station", "sim", "--procedure", K_SCALE, "--instrument-model",
              "FOG-1", "--instrument-serial", "SN42", "--operator", "alice")
    lines = r.stdout.splitlines()
    check(len(lines) == 1 and SESSION_ID.match(lines[0]),
          f"start did not print the session id alone on stdout: {r.stdout!r}")
    session = lines[0]
    check(f"{RUNS} runs, {READINGS} readings" in r.stderr, f"start's summary: {r.stderr}")

    # Busy: one session per station.
    r = d.cli("start", "--station", "sim", "--procedure", K_SCALE, "--instrument-model",
              "FOG-1", "--instrument-serial", "SN43", "--operator", "bob", check=False)
    check(r.returncode == 1, f"second start: exit {r.returncode}, expected 1")
    check("busy" in r.stderr and "one session per station" in r.stderr and session in r.stderr,
          f"second start's refusal: {r.stderr}")

    s = d.wait_for(session, lambda s: s["run"]["index"] is not None, "the first run")
    check(s["state"] == "running", f"state {s['state']}")
    check(s["run"]["count"] == RUNS and s["readings"]["total"] == READINGS,
          f"status counts {s['run']} {s['readings']}")
    check(s["run"]["key"] == keys[s["run"]["index"]], f"run key {s['run']}")
    check(0.0 <= s["progress_pct"] <= 100.0, f"progress {s['progress_pct']}")
    check(s["operator"] == "alice" and s["instrument"] == {"model": "FOG-1", "serial": "SN42"},
          f"identity {s}")
    human = d.cli("status", session).stdout
    check(re.search(r"^state\s+running", human, re.M), f"human status: {human}")
    check(re.search(r"^readings\s+\d/6 committed", human, re.M), f"human status: {human}")
    check(re.search(r"^run\s+\d/6", human, re.M), f"human status: {human}")

    # Deferred pause, asked during the rest of run 1 (its reading committed): the session
    # pauses when run 1 ends, with exactly run 1's reading.
    d.wait_for(session, lambda s: s["readings"]["committed"] >= 1, "reading 1")
    r = d.cli("pause", session)
    check("next run boundary" in r.stdout, f"deferred pause reply: {r.stdout}")
    s = d.status(session)
    check(s["state"] == "paused" or (s["state"] == "running" and s["pause_requested"]),
          f"after a deferred pause: {s['state']} pause_requested {s['pause_requested']}")
    s = d.wait_for(session, lambda s: s["state"] == "paused", "the deferred pause", 20)
    check(s["readings"]["committed"] == 1, f"paused at a boundary with {s['readings']}")
    check(len(d.readings(session)) == 1, "the journal disagrees with the status")
    time.sleep(1.0)  # 30 station s at this pace: a running session would have moved on
    s = d.status(session)
    check(s["state"] == "paused" and s["readings"]["committed"] == 1,
          f"while paused: {s['state']} {s['readings']}")
    pauses = d.events(session, "pause")
    check(len(pauses) == 1 and "run boundary" in pauses[0]["reason"], f"pause events {pauses}")
    shown = d.json("show", session)
    check(shown["runs"]["committed"] == 1 and shown["readings"] == 1, f"show {shown['runs']}")
    # The reply carries the state at the moment of the request; the session's thread
    # resumes right after.
    r = d.cli("resume", session)
    check(r.stdout.startswith(f"session {session}: "), f"resume reply {r.stdout}")
    d.wait_for(session, lambda s: s["state"] == "running", "running after resume", 5)

    # Immediate pause during run 2's rest (reading 2 committed): run 2 is interrupted, its
    # reading discarded, and it is redone from its start after the resume.
    d.wait_for(session, lambda s: s["readings"]["committed"] >= 2, "reading 2")
    t0 = time.time()
    d.cli("pause", session, "--immediate")
    s = d.wait_for(session, lambda s: s["state"] == "paused", "the immediate pause", 5)
    check(time.time() - t0 < 3.0, f"an immediate pause took {time.time() - t0:.1f} s")
    check(len(d.readings(session)) == 1, f"journal after the immediate pause: "
          f"{d.readings(session)} (run 2's reading must be discarded)")
    check(s["readings"]["committed"] == 1,
          f"status after the immediate pause says {s['readings']}, the journal 1 reading")
    pauses = d.events(session, "pause")
    check(len(pauses) == 2 and "immediate" in pauses[1]["reason"]
          and "redone" in pauses[1]["reason"], f"pause events {pauses}")
    d.cli("resume", session)

    r = d.cli("watch", session, timeout=60)
    check(r.returncode == 0, f"watch exited {r.returncode}")
    s = d.status(session)
    check(s["state"] == "finished" and s["readings"]["committed"] == READINGS,
          f"after watch: {s['state']} {s['readings']}")
    rows = d.readings(session)
    check([i for i, _ in rows] == list(range(READINGS)), f"reading indices {rows}")
    check([k for _, k in rows] == keys, f"reading run keys {rows}")
    # Every run started once, run 2 twice (interrupted, then redone).
    steps = [e["reason"] for e in d.events(session, "step")]
    for i, key in enumerate(keys):
        n = sum(1 for reason in steps if reason == f"run {i + 1}/{RUNS} {key}")
        check(n == (2 if i == 1 else 1), f"run {i + 1} started {n} times: {steps}")
    check(len(d.events(session, "finish")) == 1, "no finish event")

    out = tempfile.mkdtemp(prefix="cli-export-")
    d.cli("export", session, "--out", out)
    for name in ("raw.csv", "results.json", "certificate.pdf"):
        check(os.path.getsize(os.path.join(out, name)) > 0, f"export: {name} empty or missing")
    with open(os.path.join(out, "results.json")) as f:
        json.load(f)
    with open(os.path.join(out, "raw.csv")) as f:
        data = [ln for ln in f.read().splitlines() if ln and not ln.startswith("#")]
    check(len(data) == 1 + READINGS, f"raw.csv: {len(data)} lines, expected header + 6")
    created = d.json("show", session)["session"]["created_at"][:10]
    ref = tempfile.mkdtemp(prefix="cli-reference-")
    d.reference_run(K_SCALE + ".yaml", session, created, ref)
    for name in ("raw.csv", "certificate.pdf"):
        with open(os.path.join(out, name), "rb") as a, open(os.path.join(ref, name), "rb") as b:
            da, db = a.read(), b.read()
        check(da == db, f"{name} differs from gyrocal run's ({len(da)} and {len(db)} bytes)")
    print(f"k-scale-factor: paused twice, {READINGS} readings once each, certificate "
          f"identical to gyrocal run's")


def test_abort(d):
    session = d.start_session(K_SCALE)
    d.wait_for(session, lambda s: s["run"]["index"] is not None, "the first run")
    r = d.cli("abort", session, "--operator", "alice")
    check(r.returncode == 0, "abort failed")
    s = d.wait_for(session, lambda s: s["state"] == "aborted", "the abort", 10)
    aborts = d.events(session, "abort")
    check(len(aborts) == 1 and aborts[0]["reason"] == "aborted by operator alice",
          f"abort events {aborts}")
    r = d.cli("abort", session, "--operator", "alice", check=False)
    check(r.returncode == 1 and "invalid_state" in r.stderr and "aborted" in r.stderr,
          f"second abort: exit {r.returncode}: {r.stderr}")
    r = d.cli("certificate", session, "--out", os.path.join(d.dir, "x.pdf"), check=False)
    check(r.returncode == 1 and "not_found" in r.stderr, f"certificate of an aborted session: "
          f"exit {r.returncode}: {r.stderr}")


def test_unattended_accepted(d):
    # k-scale-factor needs nobody: no prompt, and the sim table points its own axis.
    session = d.start_session(K_SCALE, unattended=True)
    s = d.status(session)
    check(s["unattended"] is True and s["state"] == "running", f"unattended start: {s}")
    d.cli("abort", session)
    d.wait_for(session, lambda s: s["state"] == "aborted", "the abort", 10)


def test_confirm(d):
    session = d.start_session("clause7/full")
    s = d.wait_for(session, lambda s: s["prompt"] is not None, "the first prompt", 10)
    check(s["prompt"]["id"] == "p1", f"prompt {s['prompt']}")
    check(s["prompt"]["text"].startswith("Mount the instrument"), f"prompt {s['prompt']}")
    check(s["readings"]["committed"] == 0, "readings before the instrument was mounted")
    human = d.cli("status", session).stdout
    check("prompt     p1: Mount the instrument" in human, f"human status {human}")
    time.sleep(0.5)
    check(d.status(session)["prompt"]["id"] == "p1", "the prompt went away unanswered")
    # An immediate pause withdraws the prompt; resuming asks it again (p2: its run is redone).
    d.cli("pause", session, "--immediate")
    s = d.wait_for(session, lambda s: s["state"] == "paused", "the pause during the prompt", 10)
    check(s["prompt"] is None, f"a paused session keeps no prompt: {s['prompt']}")
    d.cli("resume", session)
    s = d.wait_for(session, lambda s: s["prompt"] is not None, "the prompt asked again", 10)
    check(s["prompt"]["id"] == "p2" and s["prompt"]["text"].startswith("Mount the instrument"),
          f"the prompt again: {s['prompt']}")
    d.cli("confirm", session)
    s = d.wait_for(session, lambda s: s["prompt"] is None and s["step"] != "", "the next step", 10)
    check(s["state"] == "running", f"after confirm: {s['state']}")
    confirms = d.events(session, "confirm")
    check(len(confirms) == 1 and confirms[0]["reason"].startswith("p2: Mount the instrument"),
          f"confirm events {confirms}")
    r = d.cli("confirm", session, check=False)
    check(r.returncode == 1 and "no pending prompt" in r.stderr,
          f"confirm without a prompt: exit {r.returncode}: {r.stderr}")
    d.cli("abort", session)
    d.wait_for(session, lambda s: s["state"] == "aborted", "the abort", 10)


def main():
    build, source = sys.argv[1], sys.argv[2]
    d = Daemon(build, source, station_extra="  run_scoped: true\n", speed=SPEED)
    try:
        d.start()
        keys = validate_counts(d)
        test_unattended(d)
        test_run_pause_resume_export(d, keys)
        test_abort(d)
        test_unattended_accepted(d)
        test_confirm(d)
        print("cli flow: ok")
    finally:
        d.close()


if __name__ == "__main__":
    main()
