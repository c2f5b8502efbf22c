"""gyrocald against a hostile or careless client (issue 14): one bad line, many connections,
clients that never read, names that would forge log lines, an abort in the last moment, and a
journal deleted or made read-only under the daemon. Each check failed on the daemon before
issue 14 (exit 134, a dead acceptor, 650 MB, a forged line, a dropped abort, readings written
into an unlinked file) and must pass now.

usage: hostile_test.py BUILD_DIR SOURCE_DIR [CHECK ...]   (all checks when none is named)"""

import errno
import json
import os
import resource
import socket
import sqlite3
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import PROMPT_LAST, TIME_SCALE, Daemon, RawClient  # noqa: E402


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def error_of(reply, code, *words):
    check(reply.get("ok") is False, f"expected an error reply, got {str(reply)[:300]}")
    err = reply["error"]
    check(err["code"] == code, f"expected {code}, got {err}")
    for w in words:
        check(w in err["message"], f"{code} message lacks {w!r}: {err['message']}")
    return err["message"]


def still_up(d):
    c = d.raw()
    try:
        r = c.request({"verb": "list"})
        check(r.get("ok") is True, f"list: {r}")
    finally:
        c.close()
    check(d.proc.poll() is None, f"gyrocald exited {d.proc.returncode}: {d.log_text()}")


def start_req(operator="alice", procedure="clause7/k-scale-factor"):
    return {"verb": "start", "station": "sim", "procedure": procedure,
            "instrument_model": "FOG-1", "instrument_serial": "SN42", "operator": operator}


# --- 14.1, 14.2: one line must not end the daemon -------------------------------------------

def test_numbers_and_nesting(build, source):
    d = Daemon(build, source)
    try:
        d.start()
        c = d.raw()
        # One version (issue 15): the banner's release is what `gyrocal --version` says.
        version = d.cli("--version").stdout.split()[-1]
        check(c.banner["release"] == version, f"banner {c.banner} against --version {version}")
        # Six of these exhausted StartLimitBurst=5 before: each one was exit 134.
        for _ in range(6):
            c.send_bytes(b'{"id":1e400,"verb":"list"}\n')
            error_of(c.reply(), "bad_request", "field 'id'", "1e400")
        c.send_bytes(b'{"verb":"status","session":"s","x":-1E+999}\n')
        error_of(c.reply(), "bad_request", "field 'x'")
        # 20,000 levels overflowed the stack while decoding (under ASan); the line is 40 KB,
        # inside the 64 KiB line limit, so it reaches the decoder.
        c.send_bytes(b'{"verb":"list","x":' + b"[" * 20000 + b"]" * 20000 + b"}\n")
        error_of(c.reply(), "bad_request", "nests deeper than the limit of 64")
        c.send_bytes(b'{"verb":"list","verb":"start"}\n')
        error_of(c.reply(), "bad_request", "duplicate field 'verb'")
        r = c.request({"id": "after", "verb": "list"})
        check(r.get("ok") is True and r["id"] == "after", f"the same connection after: {r}")
        c.close()
        still_up(d)
        print("numbers and nesting: bad_request each, the daemon up")
    finally:
        d.close()


# --- 14.8: names ---------------------------------------------------------------------------

def test_control_characters(build, source):
    d = Daemon(build, source)
    # A station file whose name carries an ESC sequence and a line break: the daemon logs the
    # station's name, which must come out escaped.
    evil = "lab\x1b[31m\nFORGED gyrocald: session x finished"
    with open(os.path.join(d.stations, "sim.yaml")) as f:
        text = f.read()
    with open(os.path.join(d.stations, evil + ".yaml"), "w") as f:
        f.write(text)
    try:
        d.start()
        c = d.raw()
        error_of(c.request(start_req("bob\nsession sim-x: finished")), "bad_request",
                 "'operator'", "U+000A")
        error_of(c.request(start_req("bob\u0000mallory")), "bad_request", "'operator'",
                 "U+0000")
        error_of(c.request(start_req("\u001b]0;owned\u0007eve")), "bad_request", "U+001B")
        r = c.request({"verb": "list"})
        check(r["sessions"] == [], f"a refused start made a session: {r['sessions']}")
        c.close()
        log = d.log_bytes()
        check(b"\x1b" not in log, "a raw ESC reached the log")
        check(b"\nFORGED" not in log, "a station name forged a log line")
        check(b"lab\\e[31m\\nFORGED" in log, f"the escaped name is not in the log: {log[-800:]}")
        out = d.cli("list").stdout
        check("\x1b" not in out and "\nFORGED" not in out, f"raw control bytes in list: {out!r}")
        check("lab\\e[31m\\nFORGED" in out, f"list does not show the escaped name: {out!r}")
        print("control characters: refused in names, escaped in the log and the CLI")
    finally:
        d.close()


# --- 14.4: descriptors and idle clients ----------------------------------------------------

def test_descriptors(build, source):
    # The client side needs its own descriptors for 1,000 sockets.
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 4096), hard))
    d = Daemon(build, source)
    try:
        d.start(nofile=64)
        socks = []
        refused_at_connect = 0
        for _ in range(1000):
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.setblocking(False)
            try:
                s.connect(d.socket)
            except (BlockingIOError, InterruptedError):
                pass  # in the backlog
            except OSError as e:
                if e.errno not in (errno.EAGAIN, errno.ECONNREFUSED):
                    raise
                refused_at_connect += 1
                s.close()
                continue
            socks.append(s)
        time.sleep(1.0)
        # Whoever got in got a banner or a `busy` line; nobody hangs the daemon.
        busy = banners = 0
        for s in socks:
            try:
                data = s.recv(4096)
            except (BlockingIOError, OSError):
                continue
            busy += data.count(b'"busy"')
            banners += data.count(b'"class":"VERSION"')
        check(d.proc.poll() is None, f"gyrocald exited: {d.log_text()}")
        for s in socks:
            s.close()
        # Every descriptor comes back; the acceptor was re-armed after EMFILE.
        deadline = time.time() + 20
        while True:
            try:
                still_up(d)
                break
            except (AssertionError, OSError, EOFError):
                if time.time() > deadline:
                    raise
                time.sleep(0.2)
        log = d.log_text(None)
        check("the limit is 32" in log or "Too many open files" in log,
              f"neither the connection cap nor EMFILE was logged: {log[-1500:]}")
        print(f"descriptors: 1000 connections at LimitNOFILE=64 ({banners} banners, {busy} busy, "
              f"{refused_at_connect} refused at connect); list served afterwards")
    finally:
        d.close()
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))


def test_idle_and_half_line(build, source):
    d = Daemon(build, source, extra_config="clients: { idle_s: 2, partial_line_s: 1 }\n")
    try:
        d.start()
        silent = d.raw()
        half = d.raw()
        half.send_bytes(b'{"verb":"li')
        sub = d.raw()
        r = sub.request({"verb": "subscribe"})
        check(r.get("ok") is True, f"subscribe {r}")
        t0 = time.time()

        def closed_within(c, seconds):
            try:
                c.line(timeout=seconds)
            except EOFError:
                return time.time() - t0
            return None

        t_half = closed_within(half, 5)
        check(t_half is not None and t_half < 4, f"the half-line client was not closed ({t_half})")
        t_silent = closed_within(silent, 6)
        check(t_silent is not None and t_silent >= 1.5, f"the silent client: {t_silent}")
        # The subscriber waits for events, and is kept.
        r = sub.request({"verb": "list"})
        check(r.get("ok") is True, "the idle subscriber was closed")
        log = d.log_text()
        check("left a line unfinished" in log and "was idle for more than" in log, log[-1500:])
        for c in (silent, half, sub):
            c.close()
        print(f"idle clients: half line closed after {t_half:.1f} s, silent after "
              f"{t_silent:.1f} s, the subscriber kept")
    finally:
        d.close()


# --- 14.5: clients that never read ------------------------------------------------------------

def test_reply_amplification(build, source):
    if "ASAN_OPTIONS" in os.environ:
        # ASan keeps up to 256 MB of freed blocks in quarantine; 16 MB still catches a use
        # after free of a reply, and leaves the growth to the daemon's own queues.
        os.environ["ASAN_OPTIONS"] += ":quarantine_size_mb=16"
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 4096), hard))
    d = Daemon(build, source)
    try:
        d.start()
        session = d.start_session("clause7/k-scale-factor")
        d.wait_for(session, lambda s: s["state"] == "finished", "the short session", 60)
        base = d.rss_kib()
        request = (json.dumps({"verb": "certificate", "session": session}) + "\n").encode()
        clients = []
        peak = base
        for i in range(100):
            c = RawClient(d.socket)
            c.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            c.sock.setblocking(False)
            try:
                c.sock.send(request * 50)  # 50 certificates each, never read
            except OSError:
                pass
            clients.append(c)
            if i % 10 == 9:
                peak = max(peak, d.rss_kib())
        for _ in range(20):
            time.sleep(0.25)
            peak = max(peak, d.rss_kib())
        check(d.proc.poll() is None, f"gyrocald exited: {d.log_text()}")
        if TIME_SCALE > 1:
            # A sanitizer's build: its shadow memory and quarantine are most of the RSS
            # (ASan's base alone is ~90 MB), so the bound is on the growth, which without
            # back-pressure would be the 235 MB of queued certificates (100 × 50 × 47 kB).
            # TSan shadows every application byte with 4 more plus metadata: the release
            # build's 36 MB of growth is 168 MB there, so its bound is 5 × 100 MB (the
            # unbounded queues would be over 1 GB).
            bound_mb = 500 if "TSAN_OPTIONS" in os.environ else 100
            check(peak - base < bound_mb * 1024,
                  f"RSS grew by {(peak - base) / 1024:.0f} MB (from {base / 1024:.0f} MB), "
                  f"beyond {bound_mb} MB")
        else:
            check(peak < 100 * 1024,
                  f"RSS reached {peak / 1024:.0f} MB (from {base / 1024:.0f} MB)")
        for c in clients:
            c.close()
        still_up(d)
        print(f"100 clients that never read: RSS {base / 1024:.1f} MB -> peak {peak / 1024:.1f} MB")
    finally:
        d.close()
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))


# --- 14.9: an abort in the last moment ---------------------------------------------------------

def test_abort_race(build, source):
    d = Daemon(build, source)
    try:
        d.start()
        c = d.raw()
        late = 0
        for attempt in range(8):
            deadline = time.time() + 10
            while True:  # the previous session's thread may still be ending
                r = c.request(start_req())
                if r.get("ok") is True or r["error"]["code"] != "busy" or time.time() > deadline:
                    break
                time.sleep(0.05)
            check(r.get("ok") is True, f"start {r}")
            session, total = r["session"], r["readings"]
            acked = None
            # Ask for the abort once the last reading is in: the session is making its results.
            while acked is None:
                s = c.request({"verb": "status", "session": session})["session"]
                if s["readings"]["committed"] >= total or s["state"] != "running":
                    a = c.request({"verb": "abort", "session": session, "operator": "alice"})
                    acked = a.get("ok") is True
            s = d.wait_for(session, lambda s: s["state"] in ("finished", "aborted", "broken"),
                           "the session's end", 60)
            if acked:
                late += 1
                check(s["state"] == "aborted",
                      f"attempt {attempt}: the abort was acknowledged, then the session ended "
                      f"{s['state']}")
            else:
                check(s["state"] == "finished", f"attempt {attempt}: refused abort, {s['state']}")
        c.close()
        print(f"abort race: {late} of 8 aborts acknowledged after the last reading, each honoured")
    finally:
        d.close()


# --- 14.7: the journal ---------------------------------------------------------------------

def test_journal_deleted(build, source):
    d = Daemon(build, source, speed=20.0)
    try:
        d.start()
        session = d.start_session("clause7/k-scale-factor")
        d.wait_for(session, lambda s: s["readings"]["committed"] >= 1, "a first reading", 60)
        for suffix in ("", "-wal", "-shm"):
            try:
                os.remove(d.database + suffix)
            except FileNotFoundError:
                pass
        s = d.wait_for(session, lambda s: s["state"] != "running", "the fault", 10)
        check(s["state"] == "paused" and "deleted" in s["reason"],
              f"after rm journal.sqlite*: {s['state']} ({s['reason']})")
        check("deleted while the daemon had it open" in d.log_text(), d.log_text())
        still_up(d)
        print(f"journal deleted: the session paused: {s['reason'][:100]}")
    finally:
        d.close()


def test_journal_read_only(build, source):
    d = Daemon(build, source)
    try:
        d.start()
        d.term()
        if subprocess.run(["chattr", "+i", d.database], capture_output=True).returncode != 0:
            print("journal read-only: SKIP (chattr +i is not supported here)")
            return
        try:
            d.proc = subprocess.Popen([d.gyrocald(), "--config", d.config], stdout=d.log,
                                      stderr=d.log)
            code = d.proc.wait(timeout=30)
            check(code != 0, "gyrocald came up on an immutable journal")
            check("read-only" in d.log_text(), f"no reason given: {d.log_text()}")
            print(f"journal read-only: gyrocald exited {code} naming it")
        finally:
            subprocess.run(["chattr", "-i", d.database])
    finally:
        d.close()




def test_disk_full(build, source):
    d = Daemon(build, source, extra_procedures={"test/prompt-last.yaml": PROMPT_LAST})
    mount = d.journal_on_tmpfs()  # daemon_harness.py: shared with records_test.py
    if mount is None:
        print("disk full: SKIP (cannot mount a tmpfs here)")
        d.close()
        return
    filler = os.path.join(mount, "filler")
    try:
        d.start()
        session = d.start_session("test/prompt-last")
        d.wait_for(session, lambda s: s["prompt"] is not None, "the last prompt", 60)
        # The disk fills while the session waits, to the last byte; unbuffered, so closing
        # the file does not raise ENOSPC again flushing what did not fit.
        with open(filler, "wb", buffering=0) as f:
            for size in (65536, 4096, 1):
                try:
                    while True:
                        f.write(b"\0" * size)
                except OSError as e:
                    check(e.errno == errno.ENOSPC, f"filling the disk: {e}")
        d.cli("confirm", session)
        # Its end cannot be recorded; every reply says broken, never "running".
        s = d.wait_for(session, lambda s: s["state"] != "running", "the session's end", 30)
        time.sleep(1.5)  # the daemon reaps the ended thread
        s = d.status(session)
        check(s["state"] == "broken" and "not yet recorded" in s["reason"],
              f"status: {s['state']} ({s['reason']})")
        listed = [x for x in d.json("list")["sessions"] if x["id"] == session]
        check(listed and listed[0]["state"] == "broken", f"list: {listed}")
        check(d.json("show", session)["session"]["state"] == "broken", "show")
        db = sqlite3.connect(f"file:{d.database}?mode=ro", uri=True)
        journalled = db.execute("SELECT state FROM sessions WHERE id = ?", (session,)).fetchone()
        db.close()
        check(journalled == ("running",), f"the journal already holds {journalled}")
        os.remove(filler)  # space again: the state is recorded within a few seconds
        deadline = time.time() + 10
        while True:
            db = sqlite3.connect(f"file:{d.database}?mode=ro", uri=True)
            journalled = db.execute("SELECT state FROM sessions WHERE id = ?",
                                    (session,)).fetchone()
            db.close()
            if journalled == ("broken",):
                break
            check(time.time() < deadline, f"never recorded: {journalled}; {d.log_text()}")
            time.sleep(0.2)
        check("is recorded now" in d.log_text(), d.log_text())
        print(f"disk full: shown broken from memory, recorded once there was space: "
              f"{s['reason'][:90]}")
    finally:
        if d.proc is not None and d.proc.poll() is None:
            d.proc.kill()
            d.proc.wait(timeout=10)
        subprocess.run(["umount", "-l", mount], capture_output=True)
        d.close()


# 60 campaigns in one procedure: the engine's budget refuses it (30 of them are estimated at
# 5.9 days of station time, the limit is a week), but only after compiling some 35 of them,
# which takes a while.
SLOW_TO_COMPILE = "procedure: slow\nspec_clause: \"7\"\ntitle: Sixty campaigns\n" \
    "requires: { axis: up }\nsteps:\n" + "  - include: ../clause7/full.yaml\n" * 60 + \
    "analysis:\n  items: [K]\n"


def test_compile_off_loop(build, source):
    """A start whose procedure takes long to compile must not hold up other clients: the
    compile runs off the event loop (issue 14.3), so `list` on another connection is answered
    while it runs."""
    d = Daemon(build, source, extra_procedures={"test/slow.yaml": SLOW_TO_COMPILE})
    try:
        d.start()
        slow = d.raw()
        other = d.raw()
        t0 = time.time()
        slow.send(start_req(procedure="test/slow"))
        r = other.request({"verb": "list"})
        t_list = time.time() - t0
        check(r.get("ok") is True, f"list {r}")
        # The start's reply has not come yet: the list did not wait for the compile.
        slow.sock.setblocking(False)
        try:
            early = slow.sock.recv(65536)
        except BlockingIOError:
            early = b""
        slow.sock.setblocking(True)
        slow.pending += early
        check(b"\n" not in slow.pending,
              f"the start was answered before a list sent after it: {slow.pending[:300]}")
        reply = slow.reply(timeout=60)
        t_start = time.time() - t0
        error_of(reply, "bad_request", "does not compile", "limit")
        still_up(d)
        print(f"compile off the loop: list answered after {t_list:.3f} s while the start's "
              f"compile took {t_start:.2f} s ({reply['error']['message'][:100]})")
    finally:
        d.close()


CHECKS = {
    "numbers": test_numbers_and_nesting,
    "names": test_control_characters,
    "descriptors": test_descriptors,
    "idle": test_idle_and_half_line,
    "amplification": test_reply_amplification,
    "abort_race": test_abort_race,
    "journal_deleted": test_journal_deleted,
    "journal_read_only": test_journal_read_only,
    "disk_full": test_disk_full,
    "compile_off_loop": test_compile_off_loop,
}


def main():
    build, source = sys.argv[1], sys.argv[2]
    names = sys.argv[3:] or list(CHECKS)
    for name in names:
        CHECKS[name](build, source)
    print("hostile: ok")


if __name__ == "__main__":
    main()
