"""Alerts end to end (issue 13; docs/console.md "Alerts"): gyrocald with an `alerts:` webhook to a local
HTTP receiver (http.server on 127.0.0.1, port 0, in a thread), the sim station's scheduled link
losses as the events.

three_losses: three gyro link losses in clause7/position-deviation.yaml (12 runs of about 70 s
  of station time), each one back and settled long before the next, give exactly three
  `suspended` and three `resumed` alerts, then one `finished`, each with its session, reason,
  station time and `at`. per_minute is raised to 10 here, since at this pace the whole session
  takes seconds and seven alerts would otherwise be rate-limited (the limit is the other test).
flapping: a gyro link lost for 0.6 s every 1.2 s of station time at sim_speed 20, i.e. 1,000
  times a real minute (the minute the rate limit counts), with the suspenders' settle_s 0: the
  session suspends and resumes as fast as its readings and polls allow, hundreds of times a
  minute. The receiver gets at most 5 alerts in any 60 s (the summary included: docs/console.md
  "Alerts") and, once the first alert has left the window, one `summary` counting what was
  held back, which the journal's suspend and resume events bound.

usage: alerts_test.py BUILD_DIR SOURCE_DIR three_losses|flapping"""

import json
import os
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, scaled  # noqa: E402

PROCEDURE = "clause7/position-deviation"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


class Receiver:
    """The webhook: keeps (monotonic arrival time, path, content type, JSON) of every POST."""

    def __init__(self):
        self.got = []
        self.lock = threading.Lock()
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def do_POST(self):
                n = int(self.headers.get("Content-Length", "0"))
                body = self.rfile.read(n)
                with outer.lock:
                    outer.got.append((time.monotonic(), self.path,
                                      self.headers.get("Content-Type"), json.loads(body)))
                self.send_response(200)
                self.send_header("Content-Length", "0")
                self.end_headers()

            def log_message(self, *args):
                pass

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()

    def url(self):
        return f"http://127.0.0.1:{self.server.server_address[1]}/hook"

    def alerts(self):
        with self.lock:
            return list(self.got)

    def wait(self, pred, what, seconds):
        deadline = time.monotonic() + scaled(seconds)
        while time.monotonic() < deadline:
            if pred(self.alerts()):
                return self.alerts()
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for {what}; got {[a[3] for a in self.alerts()]}")

    def close(self):
        self.server.shutdown()
        self.server.server_close()


def alerts_config(url, per_minute):
    return (f"alerts: {{ per_minute: {per_minute}, "
            f"webhooks: [ {{ url: \"{url}\", timeout_s: 5 }} ] }}\n")


def test_three_losses(build, source):
    # Losses at 100, 400 and 700 s of station time, 80 s each: longer than a run (about
    # 70 s), so each takes the gyro's reading of at least one run. Back at 180, 480, 780,
    # resumed settle_s (5 s) later; each is over long before the next.
    losses, lost_s, settle_s = [100.0, 400.0, 700.0], 80.0, 5.0
    entries = ", ".join(f"{{ device: gyro, start_s: {t}, duration_s: {lost_s} }}" for t in losses)
    extra = f"  run_scoped: true\n  faults: {{ link_loss: [ {entries} ] }}\n"
    rx = Receiver()
    d = Daemon(build, source, station_extra=extra, speed=200,
               suspenders={"settle_s": settle_s, "poll_s": 1}, extra_config=alerts_config(rx.url(), 10))
    try:
        d.start()
        session = d.start_session(PROCEDURE)
        got = rx.wait(lambda a: any(x[3]["kind"] == "finished" for x in a), "the finished alert",
                      60)
        time.sleep(0.5)  # anything after `finished` would arrive now
        got = rx.alerts()
        kinds = [a[3]["kind"] for a in got]
        check(kinds.count("suspended") == 3 and kinds.count("resumed") == 3
              and kinds.count("finished") == 1, f"alerts received: {kinds}")
        check(kinds == ["suspended", "resumed"] * 3 + ["finished"], f"their order: {kinds}")
        check(all(a[1] == "/hook" and a[2] == "application/json" for a in got),
              f"paths and types: {[(a[1], a[2]) for a in got]}")
        sus = [a[3] for a in got if a[3]["kind"] == "suspended"]
        res = [a[3] for a in got if a[3]["kind"] == "resumed"]
        for i, t in enumerate(losses):
            s, r = sus[i], res[i]
            check(s["session"] == session and r["session"] == session, f"sessions {s} {r}")
            check("link lost" in s["reason"], f"suspended reason {s['reason']}")
            # Suspended within the loss; resumed once the link is back (t + 80), its devices
            # answer and it has held for the link's own settle (link_settle_s, 1 s: issue 24.2,
            # not the laboratory's settle_s), plus a runner slice (1 s) and the table's stop:
            # within 10 s.
            check(t <= s["station_time_s"] < t + lost_s, f"suspended at {s['station_time_s']}")
            back = t + lost_s + 1.0
            check(back <= r["station_time_s"] < back + 10, f"resumed at {r['station_time_s']}")
            check(s["at"].endswith("Z") and len(s["at"]) == 24, f"at {s['at']}")
        # The journal agrees: as many suspend and resume events as alerts.
        check(len(d.events(session, "suspend")) == 3 and len(d.events(session, "resume")) == 3,
              "journal events")
        print(f"three_losses: {kinds}")
    finally:
        d.close()
        rx.close()


def test_flapping(build, source):
    # At sim_speed 20 a wall minute is 1,200 s of station time: a loss of 0.6 s every 1.2 s is
    # 1,000 a (wall) minute, the minute the rate limit counts. 1,100 of them (66 s of wall
    # time) cover the minute the summary waits for.
    speed, period, lost, start, count = 20, 1.2, 0.6, 5.0, 1100
    entries = ", ".join(f"{{device: gyro, start_s: {start + i * period:.1f}, duration_s: {lost}}}"
                        for i in range(count))
    extra = f"  run_scoped: true\n  faults: {{ link_loss: [ {entries} ] }}\n"
    rx = Receiver()
    d = Daemon(build, source, station_extra=extra, speed=speed,
               suspenders={"settle_s": 0, "poll_s": 0.1}, extra_config=alerts_config(rx.url(), 5))
    try:
        d.start()
        t0 = time.monotonic()
        session = d.start_session(PROCEDURE)
        got = rx.wait(lambda a: any(x[3]["kind"] == "summary" for x in a), "a summary", 85)
        took = time.monotonic() - t0
        times = [a[0] for a in got]
        kinds = [a[3]["kind"] for a in got]
        # The daemon's window is 60 s of its own clock; the arrival times differ from the
        # sending times by the delivery's milliseconds, so 0.5 s of slack.
        for i in range(len(times) - 5):
            check(times[i + 5] - times[i] >= 59.5,
                  f"6 alerts within {times[i + 5] - times[i]:.2f} s: {kinds[i:i + 6]}")
        # The summary is the sixth; once it is out the window has room again, so a seventh may
        # already have arrived beside it (docs/console.md "Alerts": a summary and per_minute - 1 a minute).
        check(len(kinds) >= 6 and kinds[5] == "summary" and "summary" not in kinds[:5],
              f"alerts: {kinds}")
        summary = got[5][3]
        held = sum(summary["held_back"].values())
        journal = (len(d.events(session, "suspend")) + len(d.events(session, "resume")))
        check(summary["session"] == session and summary["window_s"] == 60,
              f"summary {summary}")
        check(set(summary["held_back"]) <= {"suspended", "resumed", "finished"}, f"summary {summary}")
        # Far more than 5 flaps a minute reached the daemon, and the summary counts no more
        # than the journal's events less the 5 sent.
        check(held >= 20, f"only {held} alerts held back: the link did not flap")
        check(held <= journal - 5, f"held back {held}, journal events {journal}")
        check(times[5] - times[0] >= 59.5, f"summary {times[5] - times[0]:.1f} s after the first")
        print(f"flapping: {kinds[:5]} then a summary of {held} held back "
              f"({summary['held_back']}) {times[5] - times[0]:.1f} s after the first; "
              f"journal: {journal} suspend/resume events; {took:.1f} s")
    finally:
        d.close()
        rx.close()


def main():
    build, source, which = sys.argv[1], sys.argv[2], sys.argv[3]
    {"three_losses": test_three_losses, "flapping": test_flapping}[which](build, source)


if __name__ == "__main__":
    main()
