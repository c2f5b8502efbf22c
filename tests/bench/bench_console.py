#!/usr/bin/env python3
"""The web console's figures (issue 13): the real daemon (build/daemon/gyrocald/gyrocald) with
`http: {listen: 127.0.0.1:0}` on a temporary config with the embedded simulated station, as the
daemon's integration tests start it (tests/integration/daemon/daemon_harness.py), and its event
stream read over plain HTTP on 127.0.0.1 (docs/console.md "The web console: HTTP, tokens, metrics and
alerts").

Figures, measured in one run:
  idle RSS with HTTP on (VmRSS, /proc/PID/status), after start-up and again after the
         dashboard page, /healthz, /metrics and the API's GETs have been served
                                                                  target <= 20 MB each
  event delay: for each `reading` event of a session, from the reading's commit in the
         journal to the event's arrival at an SSE client (GET /api/v1/events), with one
         client and with --clients clients (default 8) connected          target p99 <= 1 s

How the commit is timed. The journal's readings table holds `host_time`: the daemon's wall
clock (system_clock, UTC, milliseconds, truncated) taken when the row is inserted, inside the
write transaction, before COMMIT syncs the WAL (journal.cpp, Journal::commit_reading). The
client stamps each event with time.time() (the same CLOCK_REALTIME on the same host) right
after the recv() that brought it. So

  A  host_time -> arrival   counts the commit's own sync too and reads host_time up to 1 ms
                            early: an upper bound of commit -> arrival, resolution 1 ms.
  B  row visible -> arrival a second process (not a thread: the GIL would delay the stream's
                            time stamps) opens the journal read-only (WAL: readers do not block
                            the writer) and polls it every --poll-ms for new rows, stamping
                            when each becomes visible, i.e. after COMMIT. It sees a row up to
                            one poll period (printed, measured) late, so B is a lower bound
                            and can even be slightly negative.

A is the verdict (it cannot flatter the daemon); B cross-checks it by a clock the daemon does
not write. Both ignore nothing: every reading event of the session on every client is a sample.

The session is a Bs series written for this bench (zero-stability's shape without its hour of
warm-up: --readings readings, 2 s of station time apart) at --speed x real time (default 5, so
a reading every 0.4 s of wall time, 2.5 a second, "a real-time-ish pace"); the readings do not
depend on the pace (docs/daemon.md "Sessions").

Generated into the build tree as tests/bench/bench_console (run it from there; the build and
source folders are filled in). Not a ctest test: a figure on a loaded machine is not a verdict.

usage: bench_console [--readings N] [--speed X] [--clients N] [--poll-ms MS]
                     [--build DIR] [--source DIR] [--keep]"""

import argparse
import datetime
import http.client
import json
import multiprocessing
import os
import selectors
import socket
import sqlite3
import sys
import threading
import time

BUILD_DIR = "@PROJECT_BINARY_DIR@"
SOURCE_DIR = "@PROJECT_SOURCE_DIR@"

MB = 1024 * 1024  # VmRSS is in kB (KiB); "MB" in the targets means MiB here, as bench_daemon
RSS_TARGET_MB = 20.0
DELAY_TARGET_S = 1.0
PROCEDURE = "bench/console-series"


def procedure_yaml(readings):
    """SPEC 7.3's series (procedures/clause7/zero-stability.yaml) without the warm-up: the bench
    wants many readings at a steady pace, not a zero-stability figure."""
    return f"""# A bench procedure (tests/bench/bench_console.py): {readings} Bs readings, 2 s apart.
procedure: console-series
spec_clause: "7.3"
title: Console bench series
requires: {{ axis: up }}
parameters:
  readings: {readings}
  interval: 2 s
  average: 1 s
steps:
  - run:
      - move_to: {{ angle: 0 deg, rate: $max_rate }}
      - zero: [turntable, gyro]
      - sample: {{ item: Bs, average: $average }}
      - repeat:
          count: "$readings - 1"
          steps:
            - dwell: "$interval - $average"
            - sample: {{ item: Bs, average: $average }}
analysis:
  items: [Bs]
"""


def verdict(ok):
    return "PASS" if ok else "FAIL"


def rss_line(pid):
    return (f"VmRSS {status_kib(pid, 'VmRSS')} kB = RssAnon {status_kib(pid, 'RssAnon')} + "
            f"RssFile {status_kib(pid, 'RssFile')} + RssShmem {status_kib(pid, 'RssShmem')} kB; "
            f"{len(os.listdir(f'/proc/{pid}/task'))} threads")


def get(port, path, token):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=20)
    try:
        c.request("GET", path, headers={"Authorization": "Bearer " + token} if token else {})
        r = c.getresponse()
        body = r.read()
        if r.status != 200:
            raise AssertionError(f"GET {path}: {r.status} {body[:300]!r}")
        return body
    finally:
        c.close()


def percentile(sorted_values, p):
    """The nearest-rank p-th percentile: the smallest value with at least p % at or below it."""
    if not sorted_values:
        return float("nan")
    rank = max(1, -(-len(sorted_values) * p // 100))  # ceil(n p / 100)
    return sorted_values[int(rank) - 1]


def summary(values):
    v = sorted(values)
    return len(v), percentile(v, 50), percentile(v, 99), (v[-1] if v else float("nan"))


def ms(s):
    return f"{s * 1000:.1f} ms"


def parse_utc(text):
    """host_time, "YYYY-MM-DDTHH:MM:SS.mmmZ", as Unix time."""
    t = datetime.datetime.strptime(text, "%Y-%m-%dT%H:%M:%S.%fZ")
    return t.replace(tzinfo=datetime.timezone.utc).timestamp()


class Stream:
    """One SSE client: a raw socket (so the time stamp is the recv()'s, not a library's)."""

    def __init__(self, port, token):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=10)
        self.sock.sendall(f"GET /api/v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                          f"Authorization: Bearer {token}\r\n\r\n".encode())
        self.data = b""
        self.head = None
        self.arrivals = {}  # (session, reading index) -> arrival, Unix time
        self.closed = False
        # Read the head and the ": subscribed" comment: the subscription is then in place.
        deadline = time.time() + 10
        while b": subscribed\n\n" not in self.data and time.time() < deadline:
            chunk = self.sock.recv(65536)
            if not chunk:
                break
            self.data += chunk
        head, sep, rest = self.data.partition(b"\r\n\r\n")
        if not head.startswith(b"HTTP/1.1 200 OK") or b"text/event-stream" not in head:
            raise AssertionError(f"the event stream's head: {self.data[:300]!r}")
        self.data = rest
        self.sock.setblocking(False)

    def feed(self, chunk, at):
        self.data += chunk
        while b"\n\n" in self.data:
            block, _, self.data = self.data.partition(b"\n\n")
            lines = block.decode().split("\n")
            if not lines[0].startswith("event: reading"):
                continue
            e = json.loads(lines[1][len("data: "):])
            self.arrivals.setdefault((e["session"], e["index"]), at)

    def close(self):
        self.sock.close()


def read_streams(streams, stop):
    """Reads every stream in one thread-free loop until stop() says so; each chunk is stamped
    right after its recv(), before any parsing."""
    sel = selectors.DefaultSelector()
    for s in streams:
        sel.register(s.sock, selectors.EVENT_READ, s)
    while not stop():
        for key, _ in sel.select(timeout=0.2):
            s = key.data
            try:
                chunk = s.sock.recv(65536)
            except BlockingIOError:
                continue
            at = time.time()
            if not chunk:
                sel.unregister(s.sock)
                s.closed = True
                continue
            s.feed(chunk, at)
    sel.close()


def poll_journal(database, session, poll_s, done, out):
    """B: in its own process, the time each reading row of `session` becomes visible."""
    db = sqlite3.connect(f"file:{database}?mode=ro", uri=True, timeout=5)
    seen = {}
    last = -1
    loops = 0
    t0 = time.time()
    worst_gap = 0.0
    previous = t0
    while not done.is_set():
        rows = db.execute("SELECT reading_index FROM readings WHERE session_id = ? AND "
                          "reading_index > ?", (session, last)).fetchall()
        now = time.time()
        worst_gap = max(worst_gap, now - previous)
        previous = now
        loops += 1
        for (i,) in rows:
            seen.setdefault(i, now)
            last = max(last, i)
        time.sleep(poll_s)
    db.close()
    elapsed = time.time() - t0
    out.put({"seen": seen, "period_s": elapsed / max(loops, 1), "worst_gap_s": worst_gap})


def latency_run(d, port, token, clients, readings, poll_s):
    """One session with `clients` SSE clients; returns the delays A and B over all clients."""
    streams = [Stream(port, token) for _ in range(clients)]
    ctx = multiprocessing.get_context("fork")
    done, out = ctx.Event(), ctx.Queue()
    stop = threading.Event()
    reader = threading.Thread(target=read_streams, args=(streams, stop.is_set))
    reader.start()
    poller = None
    try:
        session = d.start_session(PROCEDURE, operator="bench")
        poller = ctx.Process(target=poll_journal, args=(d.database, session, poll_s, done, out))
        poller.start()
        t0 = time.monotonic()
        while True:
            d.check_alive(f"the session with {clients} client(s)")
            s = d.status(session)
            if s["state"] == "finished":
                break
            if s["state"] in ("aborted", "broken"):
                raise AssertionError(f"session {s['state']}: {s['reason']}")
            if s["prompt"]:
                d.cli("confirm", session, "--operator", "bench")
            if time.monotonic() - t0 > 60 + readings * 2:
                raise AssertionError(f"the session did not finish: {s}")
            time.sleep(0.2)
        wall = time.monotonic() - t0
        time.sleep(0.5)  # the last events are on their way
    finally:
        stop.set()
        reader.join(timeout=10)
        done.set()
        polled = out.get(timeout=30) if poller else {"seen": {}, "period_s": 0, "worst_gap_s": 0}
        if poller:
            poller.join(timeout=10)
        for s in streams:
            s.close()
    db = sqlite3.connect(f"file:{d.database}?mode=ro", uri=True)
    rows = db.execute("SELECT reading_index, host_time FROM readings WHERE session_id = ?",
                      (session,)).fetchall()
    db.close()
    host = {i: parse_utc(t) for i, t in rows}
    a, b, missing = [], [], 0
    for s in streams:
        for i in host:
            at = s.arrivals.get((session, i))
            if at is None:
                missing += 1
                continue
            a.append(at - host[i])
            if i in polled["seen"]:
                b.append(at - polled["seen"][i])
    dropped = sum(1 for s in streams if s.closed)
    return {"session": session, "readings": len(host), "wall": wall, "a": a, "b": b,
            "missing": missing, "dropped": dropped, "poll": polled}


def report(run, clients):
    n, med, p99, mx = summary(run["a"])
    ok = p99 <= DELAY_TARGET_S and run["missing"] == 0 and run["readings"] > 0
    print(f"{clients} SSE client(s): session {run['session']}, {run['readings']} readings in "
          f"{run['wall']:.1f} s wall ({run['readings'] / run['wall']:.1f} a second); "
          f"{run['missing']} reading event(s) missing, {run['dropped']} stream(s) closed")
    print(f"  A host_time -> arrival: n {n}, median {ms(med)}, p99 {ms(p99)}, max {ms(mx)} "
          f"(target p99 <= {DELAY_TARGET_S:g} s) {verdict(ok)}")
    bn, bmed, bp99, bmx = summary(run["b"])
    p = run["poll"]
    print(f"  B row visible -> arrival: n {bn}, median {ms(bmed)}, p99 {ms(bp99)}, max {ms(bmx)} "
          f"(poll period {ms(p['period_s'])} mean, {ms(p['worst_gap_s'])} worst: B is up to that "
          f"much low; a cross-check, not the verdict)")
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--readings", type=int, default=200,
                    help="readings per session (default 200: a p99 over 200 samples per client)")
    ap.add_argument("--speed", type=float, default=5.0,
                    help="sim_speed: station seconds per real second (default 5: 2.5 readings/s)")
    ap.add_argument("--clients", type=int, default=8,
                    help="SSE clients in the second session (default 8)")
    ap.add_argument("--poll-ms", type=float, default=2.0,
                    help="the journal poller's sleep between queries (default 2 ms)")
    ap.add_argument("--build", default=BUILD_DIR)
    ap.add_argument("--source", default=SOURCE_DIR)
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = ap.parse_args()
    if args.readings < 2 or args.clients < 1:
        ap.error("--readings must be at least 2 and --clients at least 1")

    sys.path.insert(0, os.path.join(args.source, "tests", "integration", "daemon"))
    global status_kib  # the helpers above use it too
    from daemon_harness import Daemon, status_kib  # noqa: E402

    # max_connections_per_client: every client here is 127.0.0.1, and the default 8 would leave
    # no room for a GET beside 8 streams.
    # The streams' limits likewise: every stream here is one token's, from one address.
    http_config = ("http: { listen: '127.0.0.1:0', "
                   f"max_connections_per_client: {args.clients + 8}, "
                   f"max_connections: {args.clients + 16}, "
                   f"max_streams: {args.clients + 1}, max_streams_per_client: {args.clients}, "
                   f"max_streams_per_token: {args.clients} }}\n")
    d = Daemon(args.build, args.source, speed=args.speed, extra_config=http_config,
               extra_procedures={PROCEDURE + ".yaml": procedure_yaml(args.readings)})
    failed = False
    try:
        d.start()
        pid = d.proc.pid
        port = d.http_port()
        # As bench_daemon: let the stations' probe connections be torn down first.
        time.sleep(1.0)
        start_rss = status_kib(pid, "VmRSS") * 1024
        print(f"gyrocald pid {pid}, HTTP on 127.0.0.1:{port}: {d.gyrocald()}")
        print(f"  {rss_line(pid)}")
        ok = start_rss / MB <= RSS_TARGET_MB
        failed |= not ok
        print(f"idle RSS after start-up, HTTP on: {start_rss / MB:.2f} MB "
              f"(target <= {RSS_TARGET_MB:g} MB) {verdict(ok)}")

        token = d.cli("token", "create", "--name", "bench", "--scope", "view") \
            .stdout.splitlines()[0].strip()
        page = get(port, "/", None)
        served = [("/", len(page)), ("/healthz", len(get(port, "/healthz", None)))]
        for path in ("/metrics", "/api/v1/status", "/api/v1/stations", "/api/v1/sessions",
                     "/metrics"):
            served.append((path, len(get(port, path, token))))
        time.sleep(1.0)
        served_rss = status_kib(pid, "VmRSS") * 1024
        print("served: " + ", ".join(f"{p} ({n} bytes)" for p, n in served))
        print(f"  {rss_line(pid)}")
        ok = served_rss / MB <= RSS_TARGET_MB
        failed |= not ok
        print(f"idle RSS after the page, /metrics and the API's GETs: {served_rss / MB:.2f} MB "
              f"({(served_rss - start_rss) / 1024:+.0f} kB) (target <= {RSS_TARGET_MB:g} MB) "
              f"{verdict(ok)}")

        print(f"commit -> SSE arrival: {args.readings} Bs readings per session, 2 s of station "
              f"time apart, sim_speed {args.speed:g}")
        for clients in (1, args.clients):
            run = latency_run(d, port, token, clients, args.readings, args.poll_ms / 1000.0)
            failed |= not report(run, clients)
        time.sleep(1.5)
        d.check_alive("the end")
        after = status_kib(pid, "VmRSS") * 1024
        print(f"RSS after both sessions: {after / MB:.2f} MB (their certificates page in cairo "
              f"and the fonts: not a verdict; bench_daemon measures growth)")
        print(f"  {rss_line(pid)}")
        code = d.term()
        print(f"gyrocald stopped on SIGTERM, exit {code}")
    finally:
        if args.keep:
            d.keep()
        else:
            d.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
