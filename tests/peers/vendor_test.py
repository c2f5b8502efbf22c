#!/usr/bin/python3
"""stream-turntable with the shipped vendor protocol files against the vendor peers.

    vendor_test.py BUILD_DIR SOURCE_DIR CASE [CASE...]     (CASE "all" runs every case)

Issue 28, "What it must show": config/protocols/pi-gcs2.yaml over TCP and
config/protocols/newport-smc100.yaml over a pty each run tests/data/real-clock/short.yaml
against their peers (peer_station.py --turntable pi-gcs2|smc100, written from the vendors'
documentation by someone who had not read the driver nor the files: tests/peers/VENDORS.md)
within 1.05 x of the plan (see short_case for how the time is taken), with
the right angles; a following error mid-move stops the run with the controller's own error
text; `gyrocal probe` against each prints every operation's exchange and exits 0, answers a
line typed at --raw, and against a wrong protocol file names the first operation whose reply
did not parse.

The angles: the peers have no positioning error, so each reading's table_deg is its point
(30, 60, 90 deg) to the controllers' printed precision (PI: 7 decimals, SMC100: 6) and its
gyro counts (gyro_deg x K_nominal) are K_true x the point to a count, as peer_test.py bounds
them. Neither controller latches: each reading is flagged table_unlatched.
"""

import os
import re
import subprocess
import sys
import tempfile
import time

import peer_test as pt

SHORT = None  # tests/data/real-clock/short.yaml, set in main
RUN_TIMEOUT_S = 60 * pt.TIME_SCALE


def station_text(table, info):
    if table == "pi":
        tdrv = ("{ type: stream-turntable, protocol: %s, tcp: %s, max_rate_deg_s: 300, "
                "accel_deg_s2: 120 }"
                % (os.path.join(pt.SOURCE, "config/protocols/pi-gcs2.yaml"), info["pi_gcs2"]))
    else:
        tdrv = ("{ type: stream-turntable, protocol: %s, device: %s, baud: 57600, "
                "max_rate_deg_s: 300, accel_deg_s2: 120 }"
                % (os.path.join(pt.SOURCE, "config/protocols/newport-smc100.yaml"),
                   info["smc100"]))
    return """\
station: {{ name: vendor peer station }}
turntable:
  mpe_arcsec: 0.10
  max_rate_deg_s: 300
  accel_deg_s2: 120
  motorised_pointing: false
  driver: {tdrv}
gyro:
  tilt_deg: 0.1
  drift_deg_h: 0.005
  counts_per_deg: {k}
  driver: {{ type: serial-gyro, device: {gyro}, counter_bits: 32 }}
trigger: {{ driver: {{ type: host-trigger }} }}
procedure: {{ max_read_delay_s: 30 }}
""".format(tdrv=tdrv, k=pt.K_NOMINAL, gyro=info["serial_gyro"])


class Bench:
    """A vendor peer and its station file in a fresh folder."""

    def __init__(self, name, table, options=()):
        self.dir = tempfile.mkdtemp(prefix="gyrocal-vendor-%s-" % name)
        turntable = "pi-gcs2" if table == "pi" else "smc100"
        self.peer = pt.Peer(self.dir, ["--turntable", turntable] + list(options))
        self.station = os.path.join(self.dir, "station.yaml")
        with open(self.station, "w") as f:
            f.write(station_text(table, self.peer.info))

    def diag(self, p):
        return "\n--- gyrocal (tail) ---\n%s\n--- peer log (tail) ---\n%s" % (
            "\n".join((p.stdout + p.stderr).splitlines()[-25:]),
            "\n".join(self.peer.log().splitlines()[-15:]))

    def gyrocal(self, args, timeout=RUN_TIMEOUT_S):
        try:
            return subprocess.run([pt.GYROCAL] + args, stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise pt.Failure("gyrocal %s did not finish within %g s" % (args[0], timeout))

    def run_short(self):
        out = os.path.join(self.dir, "out")
        t0 = time.monotonic()
        p = self.gyrocal(["run", "--station", self.station, "--procedure", SHORT, "--out", out,
                          "--yes", "--json", "--plugins", os.path.join(pt.BUILD, "plugins"),
                          "--session-id", "vendor"])
        return p, out, time.monotonic() - t0

    def close(self, ok):
        self.peer.stop()
        if ok and not os.environ.get("GYROCAL_PEER_KEEP"):
            import shutil
            shutil.rmtree(self.dir, ignore_errors=True)
        else:
            sys.stderr.write("kept %s\n" % self.dir)


TRACE = re.compile(r"^peer\s+([\d.]+): (?:smc100|pi_gcs2)[^:]* rx '(.*?)' -> ", re.M)


def peer_span(log, table):
    """The peer's times (s) of its first move command and of its last request."""
    move = "1PA" if table == "smc" else "MOV 1 "
    first = last = None
    for m in TRACE.finditer(log):
        t = float(m.group(1))
        if first is None and m.group(2).startswith(move):
            first = t
        last = t
    return first, last


def short_case(name, table):
    b = Bench(name, table, ["--trace"])
    ok = False
    try:
        p, out, wall = b.run_short()
        pt.check(p.returncode == 0, "exit %d%s" % (p.returncode, b.diag(p)))
        import json
        with open(os.path.join(out, "results.json")) as f:
            results = json.load(f)
        rows = pt.raw_rows(os.path.join(out, "raw.csv"))
        pt.check(len(rows) == 3, "raw.csv has %d rows, expected 3%s" % (len(rows), b.diag(p)))
        places = 7 if table == "pi" else 6
        for r, point in zip(rows, (30.0, 60.0, 90.0)):
            pt.check(float(r["point_deg"]) == point, "row %r: point %s" % (r, point))
            off = abs(float(r["table_deg"]) - point)
            pt.check(off <= 0.5 * 10 ** -places + 1e-12,
                     "row %r: table_deg off its point by %g deg" % (r, off))
            # gyro_deg is counts / K_nominal: K_true x point counts, to the DAQ's count.
            counts = float(r["gyro_deg"]) * pt.K_NOMINAL
            pt.check(abs(counts - pt.K_TRUE * point) <= 1.0,
                     "row %r: gyro counts %g, K_true x point %g" % (r, counts, pt.K_TRUE * point))
            # No latch: the position is read after the trigger, at rest, and flagged so.
            pt.check("table_unlatched" in r["flags"], "row %r: not flagged table_unlatched" % r)
        plan = pt.estimate_s(b.station, SHORT)
        # The plan is the procedure's; opening the station (connect, the init sequence's
        # servo-on and reference move, which on a real stage takes as long as the stage is
        # far from its switch) is not in it. gyrocal run states both; the peer's own trace
        # times the procedure independently, from the first move command it receives to the
        # last request of the last window.
        m = re.search(r"station time ([\d.]+) s: opening the devices ([\d.]+) s, "
                      r"the procedure ([\d.]+) s against its plan of ([\d.]+) s", p.stderr)
        pt.check(m, "gyrocal run stated no station time%s" % b.diag(p))
        station_s, opened_s, procedure_s, stated_plan = (float(g) for g in m.groups())
        pt.check(abs(station_s - results["session"]["station_time_s"]) <= 0.01,
                 "stated station time %.2f s, results.json %.3f s"
                 % (station_s, results["session"]["station_time_s"]))
        pt.check(abs(stated_plan - plan) <= 0.01,
                 "stated plan %.2f s, gyrocal validate %.3f s" % (stated_plan, plan))
        first, last = peer_span(b.peer.log(), table)
        pt.check(first is not None, "the peer's trace shows no move%s" % b.diag(p))
        seen_s = last - first
        ratio = procedure_s / plan
        pt.check(ratio <= 1.05, "the procedure took %.3f s for a plan of %.3f s: %.3f x > 1.05 x%s"
                 % (procedure_s, plan, ratio, b.diag(p)))
        pt.check(seen_s <= 1.05 * plan, "the peer saw the procedure take %.3f s (first move "
                 "to last request), over 1.05 x its plan of %.3f s" % (seen_s, plan))
        # The runner cannot have taken less than the peer saw (its clock and the peer's both
        # run from CLOCK_MONOTONIC).
        pt.check(procedure_s >= seen_s - 0.01, "gyrocal states the procedure took %.3f s, the "
                 "peer saw %.3f s between its first move and last request" % (procedure_s, seen_s))
        ok = True
        return ("%s: exit 0, 3 readings at 30/60/90 deg, plan %.2f s, procedure %.2f s (%.3f x), "
                "the peer saw %.2f s, opening %.2f s, wall %.1f s"
                % (name, plan, procedure_s, ratio, seen_s, opened_s, wall))
    finally:
        b.close(ok)


def following_error_case(name, table, text):
    # The second accepted move stops half way with the controller's following error.
    b = Bench(name, table, ["--vendor-following-error-at-move", "2"])
    ok = False
    try:
        p, out, wall = b.run_short()
        pt.check(p.returncode == 1, "exit %d, expected 1%s" % (p.returncode, b.diag(p)))
        pt.check(text in p.stderr, "the controller's text %r is not in the error%s"
                 % (text, b.diag(p)))
        rows = pt.raw_rows(os.path.join(out, "raw.csv"))
        pt.check(len(rows) <= 1, "%d readings written after the fault%s" % (len(rows), b.diag(p)))
        err = [ln for ln in p.stderr.splitlines() if text in ln][0]
        ok = True
        return "%s: exit 1, %d reading(s) kept; %s" % (name, len(rows), err.strip()[:160])
    finally:
        b.close(ok)


def probe_case(name, table):
    b = Bench(name, table)
    ok = False
    try:
        p = b.gyrocal(["probe", b.station, "turntable"])
        pt.check(p.returncode == 0, "probe exit %d%s" % (p.returncode, b.diag(p)))
        for op in ("identify", "init", "status", "position", "move_to", "stop"):
            pt.check("\n%s\n  sent " % op in p.stdout, "no exchange printed for %s%s"
                     % (op, b.diag(p)))
        pt.check("every operation answered and parsed" in p.stdout, "no last line" + b.diag(p))
        exchanges = p.stdout.count("\n  sent ")
        # --raw: a line typed is sent as it is and the controller's answer printed.
        query = "POS? 1" if table == "pi" else "1TP"
        answer = "1=" if table == "pi" else "1TP"
        try:
            r = subprocess.run([pt.GYROCAL, "probe", b.station, "turntable", "--raw"],
                               input=query + "\n", stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, timeout=30)
        except subprocess.TimeoutExpired:
            raise pt.Failure("probe --raw did not finish within 30 s")
        pt.check(r.returncode == 0 and ("\n  " + answer) in r.stdout,
                 "probe --raw: exit %d, no answer to %r%s" % (r.returncode, query, b.diag(r)))
        # The other vendor's file: its identify reply pattern does not parse this controller's.
        other = "newport-smc100.yaml" if table == "pi" else "pi-gcs2.yaml"
        wrong = os.path.join(b.dir, "wrong.yaml")
        with open(b.station) as f, open(wrong, "w") as g:
            text = f.read()
            for mine in ("pi-gcs2.yaml", "newport-smc100.yaml"):
                text = text.replace("config/protocols/" + mine, "config/protocols/" + other)
            g.write(text.replace("max_rate_deg_s: 300,", "retries: 0, timeout_ms: 300, "
                                 "max_rate_deg_s: 300,"))
        q = b.gyrocal(["probe", wrong, "turntable"])
        pt.check(q.returncode == 1, "probe with the wrong file: exit %d%s" % (q.returncode,
                                                                             b.diag(q)))
        pt.check("first operation whose reply did not parse: identify" in q.stderr,
                 "the wrong file's first failing operation is not named%s" % b.diag(q))
        ok = True
        return "%s: exit 0, %d exchanges printed; with %s: exit 1, %s" % (
            name, exchanges, other, q.stderr.strip().splitlines()[-1][:140])
    finally:
        b.close(ok)


CASES = {
    "pi_tcp_short": lambda: short_case("pi_tcp_short", "pi"),
    "smc100_pty_short": lambda: short_case("smc100_pty_short", "smc"),
    "pi_following_error": lambda: following_error_case(
        "pi_following_error", "pi",
        "Motion error: position error too large, servo is switched off automatically"),
    "smc100_following_error": lambda: following_error_case(
        "smc100_following_error", "smc", "Following error"),
    "pi_probe": lambda: probe_case("pi_probe", "pi"),
    "smc100_probe": lambda: probe_case("smc100_probe", "smc"),
}


def main():
    global SHORT
    if len(sys.argv) < 4:
        sys.stderr.write(__doc__.split("\n\n")[1] + "\ncases: %s\n" % " ".join(CASES))
        return 2
    pt.BUILD, pt.SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    pt.GYROCAL = pt.find_gyrocal(pt.BUILD)
    SHORT = os.path.join(pt.SOURCE, "tests/data/real-clock/short.yaml")
    names = list(CASES) if sys.argv[3:] == ["all"] else sys.argv[3:]
    failed = 0
    for n in names:
        if n not in CASES:
            sys.stderr.write("unknown case %s\n" % n)
            return 2
        try:
            print("PASS " + CASES[n](), flush=True)
        except pt.Failure as e:
            failed += 1
            print("FAIL %s: %s" % (n, e), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
