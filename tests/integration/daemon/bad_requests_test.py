"""Bad requests on the raw control socket (the socket module, AF_UNIX, the banner read first):
each gets the error reply of the contract, and the daemon stays up and keeps serving, on the same
connection where the contract says so. Then a subscriber that never reads while a fast campaign
runs: it is dropped, and the daemon still answers.

usage: bad_requests_test.py BUILD_DIR SOURCE_DIR"""

import base64
import json
import os
import socket
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, RawClient  # noqa: E402

# A procedure with a misspelt step. Counting by hand: `spin_to` is on line 7, and its key
# starts in column 5 ("  - " takes columns 1-4).
BAD_PROCEDURE = """\
procedure: bad-step
spec_clause: "7.1"
title: A procedure with a misspelt step
requires: { axis: up }
steps:
  - move_to: { angle: 0 deg, rate: 60 deg/s }
  - spin_to: { angle: 90 deg }
analysis:
  items: [K]
"""
LINE_LIMIT = 64 * 1024  # control::LineAssembler::kDefaultLimit


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def error_of(reply, code, *words):
    check(reply.get("ok") is False, f"expected an error reply, got {reply}")
    err = reply["error"]
    check(err["code"] == code, f"expected {code}, got {err}")
    for w in words:
        check(w in err["message"], f"{code} message lacks {w!r}: {err['message']}")
    return err["message"]


def still_up(d, c=None):
    """The daemon answers `list`, on the given connection and on a fresh one."""
    if c is not None:
        r = c.request({"id": "up", "verb": "list"})
        check(r.get("ok") is True and r["id"] == "up", f"list on the same connection: {r}")
    fresh = d.raw()
    try:
        r = fresh.request({"verb": "list"})
        check(r.get("ok") is True and r["stations"][0]["name"] == "sim", f"list: {r}")
    finally:
        fresh.close()
    check(d.proc.poll() is None, f"gyrocald exited: {d.log_text()}")


def start_req(procedure, operator="alice", **extra):
    r = {"verb": "start", "station": "sim", "procedure": procedure,
         "instrument_model": "FOG-1", "instrument_serial": "SN42", "operator": operator}
    r.update(extra)
    return r


def test_malformed(d):
    c = d.raw()
    check(c.banner == {"class": "VERSION", "release": c.banner.get("release"),
                       "proto_major": 1, "proto_minor": 0}, f"banner {c.banner}")
    # Garbage: not UTF-8, a NUL, control characters.
    c.send_bytes(b"\xff\xfe\x00\x01garbage\x7f\xc3(\n")
    error_of(c.reply(), "bad_request", "malformed JSON")
    still_up(d, c)
    # Truncated JSON.
    c.send_bytes(b'{"id": 1, "verb": "li\n')
    error_of(c.reply(), "bad_request", "malformed JSON")
    still_up(d, c)
    # Not an object.
    c.send_bytes(b"[1, 2, 3]\n")
    error_of(c.reply(), "bad_request", "JSON object")
    # A 10 MB line: one oversized reply, the rest discarded up to its newline; the connection
    # goes on serving.
    big = b'{"verb": "list", "pad": "' + b"x" * (10 * 1024 * 1024) + b'"}\n'
    t0 = time.time()
    c.send_bytes(big)
    msg = error_of(c.reply(timeout=30), "oversized", str(LINE_LIMIT))
    r = c.request({"id": 7, "verb": "list"})
    check(r.get("ok") is True and r["id"] == 7,
          f"list on the connection after the oversized line: {r}")
    print(f"10 MB line: oversized ({msg}), the same connection served list after "
          f"{time.time() - t0:.2f} s")
    # A line just under the limit is read whole (and refused for its content, not its size).
    pad = LINE_LIMIT - len(b'{"verb": "list", "pad": ""}') - 10
    c.send_bytes(b'{"verb": "list", "pad": "' + b"y" * pad + b'"}\n')
    error_of(c.reply(), "bad_request", "unknown field 'pad'")
    # Unknown verb.
    error_of(c.request({"id": "u", "verb": "launch"}), "unknown_verb", "'launch'", "start")
    # Wrong types.
    m = error_of(c.request(start_req("clause7/k-scale-factor", unattended="yes")),
                 "bad_request", "'unattended'", "boolean", "a string")
    check(not d.json("list")["sessions"], f"a refused start made a session ({m})")
    error_of(c.request({"verb": "status", "session": 5}), "bad_request", "'session'",
             "a number")
    error_of(c.request({"verb": "pause", "session": "x", "immediate": 1}), "bad_request",
             "'immediate'", "boolean")
    error_of(c.request({"verb": 3}), "bad_request", "'verb'", "a number")
    error_of(c.request({"id": [1], "verb": "list"}), "bad_request", "'id'")
    # The id comes back as sent.
    r = c.request({"id": 12.5, "verb": "list"})
    check(r["id"] == 12.5, f"id {r['id']}")
    still_up(d, c)
    c.close()


def test_session_errors(d):
    c = d.raw()
    # Issue 30.5: a noncharacter in any name is refused at the door, naming the field and the
    # code point, before a session exists (it broke the session when its certificate was drawn).
    for field, text, code in (("operator", "Li\ufffe", "U+FFFE"),
                              ("customer", "ACME\uffff", "U+FFFF"),
                              ("instrument_serial", "SN\ufdd0", "U+FDD0")):
        error_of(c.request(start_req("clause7/k-scale-factor", **{field: text})), "bad_request",
                 f"field '{field}'", f"noncharacter {code}")
    before = c.request({"verb": "list"})
    check(not before.get("sessions"), f"a refused start left a session: {before}")
    error_of(c.request(start_req("clause7/no-such-procedure")), "not_found",
             "no-such-procedure")
    error_of(c.request(start_req("../etc/passwd")), "bad_request", "inside the procedures")
    m = error_of(c.request(start_req("bad/bad-step")), "bad_request", "does not compile")
    where = os.path.join(d.procedures, "bad", "bad-step.yaml") + ":7:5"
    check(where in m, f"the compile error does not name {where}: {m}")
    error_of(c.request(start_req("clause7/k-scale-factor", station="nope")), "not_found",
             "'nope'", "sim")
    error_of(c.request({"verb": "status", "session": "sim-19700101T000000-dead"}), "not_found",
             "sim-19700101T000000-dead")
    error_of(c.request({"verb": "show", "session": "nope"}), "not_found")
    error_of(c.request({"verb": "certificate", "session": "nope"}), "not_found")
    error_of(c.request({"verb": "abort", "session": "nope", "operator": "alice"}), "not_found")
    still_up(d, c)

    r = c.request(start_req("clause7/k-scale-factor"))
    check(r.get("ok") is True and r["state"] == "running" and r["runs"] == 6
          and r["readings"] == 6, f"start {r}")
    session = r["session"]
    # No prompt in k-scale-factor, running or finished.
    error_of(c.request({"verb": "confirm", "session": session, "operator": "alice"}),
             "invalid_state", "no pending prompt")
    # In virtual time k-scale-factor may finish before the next request arrives (it does under
    # a sanitizer), and a finished session refuses everything with invalid_state. The checks
    # below need a session that is certainly still running: clause7/full waits at its first
    # prompt ("Mount the instrument") until it is confirmed.
    d.wait_for(session, lambda s: s["state"] == "finished", "k-scale-factor to finish", 60)
    r = c.request(start_req("clause7/full"))
    check(r.get("ok") is True, f"start {r}")
    session = r["session"]
    d.wait_for(session, lambda s: s["prompt"] is not None, "the first prompt", 10)
    # Another client, another operator.
    other = d.raw()
    for verb in ("abort", "pause", "resume", "confirm"):
        error_of(other.request({"verb": verb, "session": session, "operator": "bob"}),
                 "forbidden", "alice", "bob")
    check(d.status(session)["state"] == "waiting", "a forbidden abort touched the session")  # at its prompt
    # A control verb without its operator is refused whoever asks (issue 14.10).
    for verb in ("abort", "pause", "resume", "confirm"):
        error_of(other.request({"verb": verb, "session": session}), "bad_request",
                 "'operator' is missing")
    check(d.status(session)["state"] == "waiting", "an abort without operator touched it")
    # Resume of a running session.
    error_of(other.request({"verb": "resume", "session": session, "operator": "alice"}),
             "invalid_state", "not paused")
    r = other.request({"verb": "abort", "session": session, "operator": "alice"})
    check(r.get("ok") is True, f"alice's abort {r}")
    d.wait_for(session, lambda s: s["state"] == "aborted", "the abort", 10)
    error_of(other.request({"verb": "abort", "session": session, "operator": "alice"}),
             "invalid_state", "aborted")
    other.close()
    still_up(d, c)
    c.close()


def test_slow_subscriber(d):
    # Subscribe to every session and never read. The kernel buffers the first events; past
    # them the daemon queues at most subscriber_queue_kib (16 KiB here), then drops the client.
    lazy = d.raw()
    lazy.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    lazy.send({"verb": "subscribe"})
    # One reader that keeps up, to prove the stream is not simply stopped for everyone.
    keen = d.raw()
    r = keen.request({"verb": "subscribe"})
    check(r.get("ok") is True and r["subscribed"] is None, f"subscribe {r}")
    t0 = time.time()
    session = d.start_session("clause7/full")
    keen_events = 0
    dropped = False
    deadline = time.time() + 40
    while time.time() < deadline:
        s = d.status(session)
        if s["prompt"]:
            d.cli("confirm", session)
        while True:
            try:
                keen.line(timeout=0.05)
                keen_events += 1
            except AssertionError:
                break
        if "client dropped: a subscriber fell" in d.log_text():
            dropped = True
            break
        if s["state"] in ("finished", "aborted", "broken"):
            break
    check(dropped, f"the lazy subscriber was not dropped; {keen_events} events went to the "
          f"keen one; log: {d.log_text()}")
    # Its connection is closed: reading what was buffered ends in EOF.
    lazy.sock.settimeout(10)
    got = 0
    while True:
        chunk = lazy.sock.recv(65536)
        if not chunk:
            break
        got += len(chunk)
    print(f"lazy subscriber dropped after {time.time() - t0:.1f} s ({got} bytes had reached "
          f"its socket); the keen one read {keen_events} events")
    lazy.close()
    r = keen.request({"verb": "status", "session": session}, timeout=10)
    check(r.get("ok") is True, f"status on the keen connection: {r}")
    keen.close()
    d.cli("abort", session, check=False)
    still_up(d)


def test_half_closed_client(d):
    """`echo request | socat - UNIX-CONNECT:...`: the client shuts its write side right after
    the request. The whole reply still arrives (here `list`, and the 30 KB certificate of a
    finished session), then the daemon closes."""
    session = d.start_session("clause7/k-scale-factor")
    d.wait_for(session, lambda s: s["state"] == "finished", "the short session to finish", 60)
    for req in ({"id": 1, "verb": "list"}, {"id": 2, "verb": "certificate", "session": session}):
        c = RawClient(d.socket)
        c.send(req)
        c.sock.shutdown(socket.SHUT_WR)
        reply = json.loads(c.line(timeout=10))
        check(reply.get("id") == req["id"] and reply.get("ok") is True,
              f"reply to a half-closed {req['verb']}: {str(reply)[:200]}")
        if req["verb"] == "certificate":
            pdf = base64.b64decode(reply["pdf_base64"])
            check(pdf.startswith(b"%PDF-") and pdf.rstrip().endswith(b"%%EOF"),
                  f"a whole PDF ({len(pdf)} bytes)")
        try:
            rest = c.line(timeout=5)
        except EOFError:
            rest = None
        check(rest is None, f"the daemon closes after the reply, not {rest!r}")
        c.close()
    still_up(d)


def main():
    build, source = sys.argv[1], sys.argv[2]
    d = Daemon(build, source, extra_procedures={"bad/bad-step.yaml": BAD_PROCEDURE},
               extra_config="subscriber_queue_kib: 16\n")
    try:
        d.start()
        test_malformed(d)
        test_session_errors(d)
        test_slow_subscriber(d)
        test_half_closed_client(d)
        print("bad requests: ok")
    finally:
        d.close()


if __name__ == "__main__":
    main()
