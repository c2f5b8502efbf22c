"""gyrocald's life: bad configurations refused before anything is created, `--check`, SIGTERM
with a session running (exit 0, checkpoint, resumed by the next daemon, finished with every
reading once and the certificate of an uninterrupted `gyrocal run`), and a session whose
station file changed while the daemon was down (broken, naming the file; never left running).

usage: lifecycle_test.py BUILD_DIR SOURCE_DIR"""

import os
import sqlite3
import stat
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402

K_SCALE = "clause7/k-scale-factor"
RUNS = READINGS = 6  # six stops, one sample each


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def run_gyrocald(build, *args):
    return run([os.path.join(build, "daemon", "gyrocald", "gyrocald")] + list(args), 30)


def test_bad_configs(build, source):
    base = tempfile.mkdtemp(prefix="gyrocald-config-")
    sock = os.path.join(base, "run", "gyrocald.sock")
    db = os.path.join(base, "journal.sqlite")
    # An empty stations folder of its own: --check reads every *.yaml there as a station.
    stations = tempfile.mkdtemp(prefix="gyrocald-stations-")
    good = [f"socket: {sock}", f"database: {db}", f"stations: {stations}",
            f"procedures: {os.path.join(source, 'procedures')}",
            "log: { level: info, sink: stderr }"]
    # (name, lines, line:column of the problem, words of the message), counted by hand:
    # lines are numbered from 1, columns too; a missing key is reported at the mapping (1:1).
    cases = [
        ("unknown key", good + ["sokcet_group: staff"], "6:1", ["sokcet_group"]),
        ("missing socket", good[1:], "1:1", ["'socket' is required"]),
        ("wrong type", good + ["sim_speed: fast"], "6:12", ["sim_speed", "'fast'"]),
        ("wrong type nested", good[:4] + ["log: { level: loud, sink: stderr }"], "5:15",
         ["level", "loud"]),
    ]
    for name, lines, where, words in cases:
        config = os.path.join(base, "gyrocald.yaml")
        with open(config, "w") as f:
            f.write("\n".join(lines) + "\n")
        for extra in ([], ["--check"]):
            r = run_gyrocald(build, "--config", config, *extra)
            check(r.returncode == 2, f"{name} {extra}: exit {r.returncode}, expected 2: "
                  f"{r.stderr}")
            check(f"{config}:{where}" in r.stderr,
                  f"{name}: stderr does not name {config}:{where}: {r.stderr}")
            for w in words:
                check(w in r.stderr, f"{name}: stderr lacks {w!r}: {r.stderr}")
            left = sorted(os.listdir(base))
            check(left == ["gyrocald.yaml"], f"{name}: a refused config created {left}")
    with open(os.path.join(base, "gyrocald.yaml"), "w") as f:
        f.write("\n".join(good) + "\n")
    r = run_gyrocald(build, "--config", os.path.join(base, "gyrocald.yaml"), "--check")
    check(r.returncode == 0 and "valid" in r.stdout, f"--check of a good config: exit "
          f"{r.returncode}: {r.stdout}{r.stderr}")
    check(sorted(os.listdir(base)) == ["gyrocald.yaml"], "--check created files")
    r = run_gyrocald(build, "--config", os.path.join(base, "nope.yaml"))
    check(r.returncode == 2 and "nope.yaml" in r.stderr, f"missing config: {r.returncode} "
          f"{r.stderr}")
    print(f"bad configs: {len(cases)} refused with exit 2 at file:line:column, nothing created")


def committed_runs(database, session):
    db = sqlite3.connect(database)
    try:
        return db.execute("SELECT COUNT(*) FROM runs WHERE session_id = ? AND "
                          "state = 'committed'", (session,)).fetchone()[0]
    finally:
        db.close()


def session_state(database, session):
    db = sqlite3.connect(database)
    try:
        return db.execute("SELECT state FROM sessions WHERE id = ?", (session,)).fetchone()[0]
    finally:
        db.close()


def test_sigterm_resume(build, source):
    d = Daemon(build, source, station_extra="  run_scoped: true\n", speed=100)
    try:
        d.start()
        session = d.start_session(K_SCALE)
        d.wait_for(session, lambda s: s["readings"]["committed"] >= 2, "reading 2", 30)
        t0 = time.time()
        code = d.term()
        check(code == 0, f"gyrocald exited {code} on SIGTERM")
        check(time.time() - t0 < 10, f"SIGTERM took {time.time() - t0:.1f} s")
        log = d.log_text()
        check("checkpoint" in log, f"the log does not say checkpoint: {log}")
        check(not os.path.exists(d.socket), "the socket file outlived the daemon")
        state = session_state(d.database, session)
        check(state == "running", f"journal state after SIGTERM: {state} (must stay resumable)")
        done = committed_runs(d.database, session)
        check(1 <= done < RUNS, f"{done} runs committed at SIGTERM")
        d.start()
        r = d.cli("watch", session, timeout=60)
        check(r.returncode == 0, f"watch after the restart exited {r.returncode}")
        resumes = [e for e in d.events(session, "resume")
                   if e["reason"].startswith("the daemon restarted")]
        check(len(resumes) == 1, f"restart resumes {resumes}")
        check(f"resuming at run {done + 1} of {RUNS}" in resumes[0]["reason"],
              f"resume reason {resumes[0]['reason']}, expected run {done + 1}")
        pauses = d.events(session, "pause")
        check(len(pauses) == 1 and pauses[0]["reason"].startswith("checkpoint"),
              f"checkpoint events {pauses}")
        rows = d.readings(session)
        check([i for i, _ in rows] == list(range(READINGS)), f"readings {rows}")
        out = tempfile.mkdtemp(prefix="lifecycle-export-")
        d.cli("export", session, "--out", out)
        ref = tempfile.mkdtemp(prefix="lifecycle-reference-")
        created = d.json("show", session)["session"]["created_at"][:10]
        d.reference_run(K_SCALE + ".yaml", session, created, ref)
        with open(os.path.join(out, "certificate.pdf"), "rb") as a, \
                open(os.path.join(ref, "certificate.pdf"), "rb") as b:
            check(a.read() == b.read(), "the resumed session's certificate differs from "
                  "gyrocal run's")
        print(f"SIGTERM: exit 0 after {done} committed runs, resumed at run {done + 1}, "
              f"{READINGS} readings once, certificate identical")
    finally:
        d.close()


def test_station_changed(build, source):
    d = Daemon(build, source, speed=100)
    try:
        d.start()
        session = d.start_session(K_SCALE)
        d.wait_for(session, lambda s: s["readings"]["committed"] >= 1, "reading 1", 30)
        check(d.term() == 0, "SIGTERM exit code")
        station = os.path.join(d.stations, "sim.yaml")
        with open(station, "a") as f:
            f.write("# recalibrated table\n")
        d.start()
        s = d.status(session)
        check(s["state"] == "broken", f"state {s['state']} after the station file changed")
        check(station in s["reason"] and "changed" in s["reason"], f"reason {s['reason']}")
        check(session_state(d.database, session) == "broken", "journal state")
        time.sleep(0.5)
        check(d.status(session)["state"] == "broken", "the broken session came back to life")
        shown = d.json("show", session)
        check(station in shown["session"]["broken_reason"], f"show {shown['session']}")
        check(len([e for e in shown["events"] if e["kind"] == "broken"]) == 1, "broken event")
        lst = d.json("list")
        check(lst["stations"][0]["session"] is None, f"the station still holds it: {lst}")
        live = d.json("status")["sessions"]
        check(live == [], f"live sessions {live}")
        r = d.cli("resume", session, check=False)
        check(r.returncode == 1 and "broken" in r.stderr, f"resume of a broken session: "
              f"{r.returncode} {r.stderr}")
        # The station is free for a new session.
        other = d.start_session(K_SCALE)
        check(d.status(other)["state"] == "running", "a new session on the freed station")
        d.cli("abort", other)
        print(f"station changed: broken ({s['reason']})")
    finally:
        d.close()


def test_socket_is_local_and_group_only(build, source):
    """The control socket is a Unix socket of mode 0660 (owner and group, nobody else), and
    the daemon listens on nothing else: no TCP or UDP socket of its own in /proc/net."""
    d = Daemon(build, source)
    try:
        d.start()
        st = os.stat(d.socket)
        check(stat.S_ISSOCK(st.st_mode), "the control path is a socket")
        check(stat.S_IMODE(st.st_mode) == 0o660, f"mode {oct(stat.S_IMODE(st.st_mode))}")
        inodes = set()
        for fd in os.listdir(f"/proc/{d.proc.pid}/fd"):
            try:
                target = os.readlink(f"/proc/{d.proc.pid}/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
        for table in ("tcp", "tcp6", "udp", "udp6"):
            with open(f"/proc/net/{table}") as f:
                for row in f.readlines()[1:]:
                    inode = row.split()[9]
                    check(inode not in inodes, f"the daemon has a {table} socket: {row.strip()}")
    finally:
        d.close()


def main():
    build, source = sys.argv[1], sys.argv[2]
    t0 = time.time()
    test_socket_is_local_and_group_only(build, source)
    test_bad_configs(build, source)
    test_sigterm_resume(build, source)
    test_station_changed(build, source)
    print(f"lifecycle: ok in {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
