#!/usr/bin/python3
"""`gyrocal run` on the real drivers against the independent peer (peer_station.py).

    peer_test.py BUILD_DIR SOURCE_DIR CASE [CASE...]     (CASE "all" runs every case)

Each case starts the peer with its fault options, writes a station file that points the real
drivers at it (modbus-turntable or serial-turntable; socketcan-gyro on the unix carrier or
serial-gyro; host-trigger), runs `gyrocal run` on a small K procedure (three runs, three
moves, three readings) and checks the exit status, results.json and raw.csv. Every wait is
bounded; the wall time of each run is printed.

Exit codes used (docs/operating.md "gyrocal run"): 0 success, 2 a procedure or station error (nothing
opened), 1 a device fault ("On a device fault the table is stopped, the readings taken so far
are written to raw.csv, and the exit status is 1").

K's bound, derived by hand. The peer's table lands exactly on its target and stands still
through the zero and the reading, and the counter is C(phi) = start + round(K_true * phi) of
the physical angle phi. A run zeroes at phi0 and reads at phi0 + theta, so its counts
Ci = round(K_true (phi0 + theta)) - round(K_true phi0) differ from K_true * theta by at most
two half counts: |Ci - K_true theta| <= 1, the mean of the ten latched counts being the same
count ten times. Ki = Ci / theta (theta = point_deg, the nominal stop, which the peer's table
meets exactly), so |Ki - K_true| <= 1 / theta and K = mean Ki is within mean(1 / theta_i) of
K_true. For 30, 60, 90 deg: 0.0204 counts/deg (7.4 ppm); for 120, 240, 360 deg: 0.0051. The
peer has no Earth rate (the station gives no latitude, so no correction is applied either),
no noise and no positioning error. K_true = 2768.4321 differs from the DAQ's nominal 2768 by
156 ppm, far outside the bound, so a driver reporting nominal-scaled angles fails the check.
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PEER = os.path.join(HERE, "peer_station.py")
PY = "/usr/bin/python3"
TIME_SCALE = float(os.environ.get("GYROCAL_TEST_TIME_SCALE", "1"))

K_TRUE = 2768.4321
K_NOMINAL = 2768
RUN_TIMEOUT_S = 90 * TIME_SCALE

PROCEDURE = """\
procedure: peer-k
spec_clause: "7.1"
title: K on the independent peer, three runs
parameters:
  rate: {rate} deg/s
steps:
  - for_each:
      var: angle
      values: [{angles}]
      run:
        - move_to: {{ angle: 0 deg, rate: max }}
        - settle: 0.5 s
        - zero: [turntable, gyro]
        - move_to: {{ angle: $angle, rate: $rate }}
        - settle: 0.5 s
        - sample: {{ item: K, point: $angle, average: 1 s }}
analysis:
  items: [K, Kl]
"""


# The same without the settle steps: a reading right after its move, as a procedure with no
# settle step takes it (issue 24.4: the in-position flag must hold before it).
PROCEDURE_NO_SETTLE = "\n".join(
    ln for ln in PROCEDURE.splitlines() if "settle:" not in ln) + "\n"


class Failure(Exception):
    pass


# A line case named "<case>@stream" runs the same case with stream-turntable and
# config/protocols/line-turntable.yaml in place of the native serial-turntable (issue 28.2:
# the protocol-file driver passes the line peer's scenarios the native driver passes).
LINE_DRIVER = "serial-turntable"


def check(cond, msg):
    if not cond:
        raise Failure(msg)


def find_gyrocal(build):
    for cand in ("daemon/cli/gyrocal", "gyrocal", "bin/gyrocal"):
        p = os.path.join(build, cand)
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    for root, _, files in os.walk(build):
        if "gyrocal" in files and os.access(os.path.join(root, "gyrocal"), os.X_OK):
            return os.path.join(root, "gyrocal")
    raise Failure("no gyrocal binary under " + build)


class Peer:
    def __init__(self, workdir, options):
        self.dir = os.path.join(workdir, "peer")
        self.err_path = os.path.join(workdir, "peer.stderr")
        self.err = open(self.err_path, "w")
        self.proc = subprocess.Popen([PY, PEER, "--dir", self.dir, "--k-true", str(K_TRUE),
                                      "--k-nominal", str(K_NOMINAL)] + options,
                                     stdout=subprocess.PIPE, stderr=self.err, text=True)
        line = self._readline(10.0)
        check(line, "peer printed no endpoints (see %s)" % self.err_path)
        self.info = json.loads(line)

    def _readline(self, timeout):
        import select
        r, _, _ = select.select([self.proc.stdout], [], [], timeout)
        return self.proc.stdout.readline() if r else ""

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self.err.close()

    def log(self):
        with open(self.err_path) as f:
            return f.read()


def station_yaml(workdir, peer, table, gyro, counter_bits, latch="command"):
    info = peer.info
    if table == "modbus":
        tdrv = ("{ type: modbus-turntable, transport: tcp, host: 127.0.0.1, port: %d, "
                "unit_id: 1, register_map: %s, response_timeout_ms: 500, latch: %s }"
                % (info["modbus_port"],
                   os.path.join(SOURCE, "config/protocols/turntable-modbus.yaml"), latch))
    elif LINE_DRIVER == "stream-turntable":
        tdrv = ("{ type: stream-turntable, protocol: %s, device: %s, max_rate_deg_s: 300, "
                "accel_deg_s2: 120, latch: command }"
                % (os.path.join(SOURCE, "config/protocols/line-turntable.yaml"), info["line"]))
    else:
        tdrv = ("{ type: serial-turntable, device: %s, max_rate_deg_s: 300, accel_deg_s2: 120, "
                "latch: command }" % info["line"])
    if gyro == "can":
        layout = os.path.join(workdir, "gyro-can.yaml")
        with open(layout, "w") as f:
            f.write("counter_bits: %d\n" % counter_bits)
        gdrv = ("{ type: socketcan-gyro, carrier: unix, path: %s, layout: %s }"
                % (info["can"], layout))
    else:
        gdrv = "{ type: serial-gyro, device: %s, counter_bits: %d }" % (info["serial_gyro"],
                                                                     counter_bits)
    return """\
station: {{ name: peer station }}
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
  driver: {gdrv}
trigger: {{ driver: {{ type: host-trigger }} }}
procedure: {{ max_read_delay_s: 30 }}
""".format(tdrv=tdrv, gdrv=gdrv, k=K_NOMINAL)


def flag_codes(results):
    codes = []

    def walk(x):
        if isinstance(x, dict):
            if "code" in x and isinstance(x["code"], str):
                codes.append(x["code"])
            for v in x.values():
                walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)

    walk(results.get("flags", []))
    return codes


def raw_rows(path):
    rows = []
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        lines = [ln.strip() for ln in f if ln.strip() and not ln.startswith("#")]
    if not lines:
        return rows
    head = lines[0].split(",")
    for ln in lines[1:]:
        rows.append(dict(zip(head, ln.split(","))))
    return rows


def k_bound(angles):
    return sum(1.0 / a for a in angles) / len(angles)


def run_case(name, table, gyro, peer_opts=(), counter_bits=32, angles=(30, 60, 90), rate=60,
             expect_rc=0, expect_flags=(), check_k=True, fault_reading_absent_from=None,
             peer_log_forbids=(), peer_log_requires=(), procedure=PROCEDURE, extra=None,
             latch="command", forbid_flags=()):
    """`extra(ctx)`, with ctx a dict (rows, results, wall, station, procedure, stderr, peer
    log), checks more and returns text for the summary."""
    """One `gyrocal run` against a fresh peer. Returns a summary line."""
    workdir = tempfile.mkdtemp(prefix="gyrocal-peer-%s-" % name)
    peer = Peer(workdir, list(peer_opts) + ["--counter-bits", str(counter_bits)])
    ok = False
    try:
        station = os.path.join(workdir, "station.yaml")
        with open(station, "w") as f:
            f.write(station_yaml(workdir, peer, table, gyro, counter_bits, latch))
        proc_path = os.path.join(workdir, "k.yaml")
        with open(proc_path, "w") as f:
            f.write(procedure.format(rate=rate,
                                     angles=", ".join("%g deg" % a for a in angles)))
        out = os.path.join(workdir, "out")
        cmd = [GYROCAL, "run", "--station", station, "--procedure", proc_path, "--out", out,
               "--yes", "--json", "--plugins", os.path.join(BUILD, "plugins"),
               "--session-id", "peer-" + name]
        t0 = time.monotonic()
        try:
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               timeout=RUN_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            raise Failure("gyrocal run did not finish within %g s" % RUN_TIMEOUT_S)
        wall = time.monotonic() - t0
        diag = "\n--- gyrocal stderr (tail) ---\n%s\n--- peer log (tail) ---\n%s" % (
            "\n".join(p.stderr.splitlines()[-25:]), "\n".join(peer.log().splitlines()[-25:]))
        check(p.returncode == expect_rc, "exit status %d, expected %d%s"
              % (p.returncode, expect_rc, diag))
        for need in peer_log_requires:
            check(need in peer.log(), "the peer's log lacks %r: the fault never happened%s"
                  % (need, diag))
        results_path = os.path.join(out, "results.json")
        rows = raw_rows(os.path.join(out, "raw.csv"))
        summary = "%s: exit %d in %.1f s wall" % (name, p.returncode, wall)
        if expect_rc == 0:
            check(os.path.exists(results_path), "no results.json" + diag)
            with open(results_path) as f:
                results = json.load(f)
            codes = flag_codes(results)
            for fl in expect_flags:
                check(fl in codes, "flag %r missing from results.json flags %r%s"
                      % (fl, codes, diag))
            for fl in forbid_flags:
                check(fl not in codes, "flag %r in results.json flags %r%s"
                      % (fl, codes, diag))
            check(len(rows) == len(angles), "raw.csv has %d rows, expected %d%s"
                  % (len(rows), len(angles), diag))
            if check_k:
                K = results["K"]["value"]
                bound = k_bound(angles)
                check(abs(K - K_TRUE) <= bound,
                      "K = %.6f, K_true = %.6f: off by %.6f counts/deg, bound %.6f%s"
                      % (K, K_TRUE, K - K_TRUE, bound, diag))
                summary += ", K = %.5f (K_true %.4f, |dK| %.5f <= %.5f)" % (
                    K, K_TRUE, abs(K - K_TRUE), bound)
            summary += ", flags %s" % sorted(set(codes))
            if extra is not None:
                summary += extra({"rows": rows, "results": results, "wall": wall,
                                  "station": station, "procedure": proc_path,
                                  "stderr": p.stderr, "peer_log": peer.log(), "diag": diag})
        else:
            # A device fault: the readings written must be whole, good readings; the faulted
            # one is not among them.
            for r in rows:
                theta = float(r["point_deg"])
                ki = float(r["gyro_counts"]) / theta
                check(abs(ki - K_TRUE) <= 1.0 / theta,
                      "raw.csv row %r: Ki %.5f is not the truth (faulted data?)%s"
                      % (r, ki, diag))
            if fault_reading_absent_from is not None:
                check(len(rows) <= fault_reading_absent_from,
                      "raw.csv has %d rows; the faulted reading (#%d) must not be among them%s"
                      % (len(rows), fault_reading_absent_from + 1, diag))
            if os.path.exists(results_path):
                with open(results_path) as f:
                    results = json.load(f)
                kv = (results.get("K") or {}).get("Ki") or []
                check(len(kv) <= len(rows), "results.json has %d Ki for %d raw rows%s"
                      % (len(kv), len(rows), diag))
            plog = peer.log()
            for bad in peer_log_forbids:
                check(bad not in plog, "the peer saw %r after the fault:\n%s"
                      % (bad, "\n".join(ln for ln in plog.splitlines() if bad in ln)))
            err_tail = [ln for ln in p.stderr.splitlines() if ln.strip()][-3:]
            summary += ", %d good readings written, results.json %s; stderr: %s" % (
                len(rows), "present" if os.path.exists(results_path) else "absent",
                " | ".join(err_tail))
        ok = True
        return summary
    finally:
        peer.stop()
        if ok and not os.environ.get("GYROCAL_PEER_KEEP"):
            shutil.rmtree(workdir, ignore_errors=True)
        else:
            sys.stderr.write("kept %s\n" % workdir)


# Latched samples: a run may latch one baseline sample at its zero and then ten for its
# reading, so run 1's reading holds latched samples 1..11 and run 2's 11..22. Sample 6 is
# inside run 1's reading either way, sample 16 inside run 2's.
CASES = {}


def case(fn):
    CASES[fn.__name__] = fn
    return fn


def _clean(table, gyro):
    return run_case("clean_%s_%s" % (table, gyro), table, gyro)


@case
def clean_modbus_can():
    return _clean("modbus", "can")


@case
def clean_modbus_serial():
    return _clean("modbus", "serial")


@case
def clean_line_can():
    return _clean("line", "can")


@case
def clean_line_serial():
    return _clean("line", "serial")


@case
def retry_can_dropped_frame():
    return run_case("retry_can_dropped_frame", "line", "can", ["--drop-latched", "6"],
                    expect_flags=["sample_retried"])


@case
def retry_serial_dropped_frame():
    return run_case("retry_serial_dropped_frame", "line", "serial", ["--drop-latched", "6"],
                    expect_flags=["sample_retried"])


@case
def retry_serial_bad_crc():
    return run_case("retry_serial_bad_crc", "line", "serial", ["--bad-crc", "6"],
                    expect_flags=["sample_retried"])


@case
def retry_can_sequence_mismatch():
    return run_case("retry_can_sequence_mismatch", "line", "can", ["--can-seq-mismatch", "6"],
                    expect_flags=["sample_retried"])


@case
def fault_gyro_bit_can():
    return run_case("fault_gyro_bit_can", "line", "can", ["--gyro-fault-from", "16"],
                    expect_rc=1, fault_reading_absent_from=1)


@case
def fault_gyro_bit_serial():
    return run_case("fault_gyro_bit_serial", "line", "serial", ["--gyro-fault-from", "16"],
                    expect_rc=1, fault_reading_absent_from=1)


@case
def fault_table_pos_status():
    # The runner reads the line table's position (POS?) before a move only where it does not
    # know it: once, before run 1's move to 0 (after it, each move starts from the last one's
    # target or a zero's 0). That POS? carries status bits 0x18 (fault, e-stop) and nothing
    # else says so: "A table reply carrying the fault or e-stop bit (the line protocol's POS?,
    # ...) is a device fault at once", so the run stops there, no reading taken, the table
    # never moved.
    return run_case("fault_table_pos_status", "line", "serial", ["--table-fault-pos", "1"],
                    expect_rc=1, fault_reading_absent_from=0,
                    peer_log_forbids=("'MOV", "'MVR", "'SPN"))


@case
def fault_table_faulted():
    # The same, the table faulted from then on (STA? too, fault code 1).
    return run_case("fault_table_faulted", "line", "serial",
                    ["--table-fault-pos", "1", "--table-fault-scope", "all"],
                    expect_rc=1, fault_reading_absent_from=0,
                    peer_log_forbids=("'MOV", "'MVR", "'SPN"))


@case
def fault_table_modbus_latch_status():
    # The Modbus table latches ten times a reading (no latch at the zero): from latch #15
    # (run 2's reading) on, register 0 carries 0x18. "A table reply carrying the fault or
    # e-stop bit (..., the Modbus latch read) is a device fault at once."
    return run_case("fault_table_modbus_latch_status", "modbus", "can",
                    ["--modbus-latch-fault", "15"], expect_rc=1, fault_reading_absent_from=1,
                    peer_log_forbids=("received after a status with the fault bits",))


@case
def counter16_can_360():
    return run_case("counter16_can_360", "modbus", "can", counter_bits=16,
                    angles=(120, 240, 360), rate=120)


@case
def counter16_serial_360():
    return run_case("counter16_serial_360", "line", "serial", counter_bits=16,
                    angles=(120, 240, 360), rate=120)


@case
def counter32_wrap_can():
    # The 32-bit counter starts 100,000 counts below its wrap: it wraps in run 2's and
    # run 3's moves (166k, 249k counts).
    return run_case("counter32_wrap_can", "line", "can", ["--counter-start", str(2**32 - 100000)])


@case
def counter32_wrap_serial():
    return run_case("counter32_wrap_serial", "modbus", "serial",
                    ["--counter-start", str(2**32 - 100000)])


@case
def hangup_line_turntable():
    # The line pty closes 3 s after its first request (in run 1 or 2) and a new pty appears
    # at the same path 2 s later.
    return run_case("hangup_line_turntable", "line", "can", ["--line-hangup", "3:2"],
                    peer_log_requires=("line: back",))


@case
def hangup_serial_gyro():
    return run_case("hangup_serial_gyro", "modbus", "serial", ["--serial-gyro-hangup", "3:2"],
                    peer_log_requires=("serial_gyro: back",))


# Issue 24.4: the drivers against what real links do, each fault one the peer makes from
# docs/protocols.md alone.

def estimate_s(station, procedure):
    """The dry run's station time: `gyrocal validate --json`'s estimated_duration_s."""
    p = subprocess.run([GYROCAL, "validate", "--station", station, "--procedure", procedure,
                        "--plugins", os.path.join(BUILD, "plugins"), "--json"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
    check(p.returncode == 0, "gyrocal validate: exit %d: %s%s" % (p.returncode, p.stdout,
                                                                  p.stderr))
    return float(json.loads(p.stdout)["estimated_duration_s"])


@case
def hangup_line_trg():
    # The peer executes the first TRG, hangs up before its reply and is back 1 s later: the
    # driver asks LAT? and takes the latch; the run finishes, flagged link_reopened.
    return run_case("hangup_line_trg", "line", "can", ["--line-hangup-on", "TRG"],
                    expect_flags=("link_reopened",))


@case
def hangup_line_trg_lost():
    # The same TRG lost with the line (never executed): LAT? shows an older latch, so the
    # driver sends it again.
    return run_case("hangup_line_trg_lost", "line", "can",
                    ["--line-hangup-on", "TRG", "--line-hangup-lost"],
                    expect_flags=("link_reopened",))


def _k_within(tolerance):
    def extra(ctx):
        K = ctx["results"]["K"]["value"]
        check(abs(K - K_TRUE) <= tolerance, "K = %.6f, off K_true by %.6f, beyond %.3f%s"
              % (K, K - K_TRUE, tolerance, ctx["diag"]))
        return ", |dK| %.5f <= %.2f counts/deg" % (abs(K - K_TRUE), tolerance)
    return extra


@case
def can_stream_1000():
    # A DAQ streaming 1000 Hz unasked from its first connect until a stream stop: the driver
    # stops it at connect and drains its socket on its own thread. K within 0.01 counts/deg of
    # the truth (the hand bound for 120, 240, 360 deg is 0.0051).
    return run_case("can_stream_1000", "modbus", "can", ["--can-stream-hz", "1000"],
                    angles=(120, 240, 360), extra=_k_within(0.01))


@case
def can_stream_1000_every_connect():
    # The stream restarts at every connect (a DAQ powered through the host's adapter).
    return run_case("can_stream_1000_every_connect", "line", "can",
                    ["--can-stream-hz", "1000", "--can-stream-every-connect"],
                    angles=(120, 240, 360), extra=_k_within(0.01))


def _within_plan(bound):
    def extra(ctx):
        plan = estimate_s(ctx["station"], ctx["procedure"])
        station_s = ctx["results"]["session"]["station_time_s"]
        ratio = station_s / plan
        check(ratio <= bound, "the runner took %.3f s for a plan of %.3f s: %.3f x, beyond "
              "%.2f x%s" % (station_s, plan, ratio, bound, ctx["diag"]))
        return (", plan %.2f s, runner %.2f s (%.3f x <= %.2f x), wall %.2f s (%.3f x)"
                % (plan, station_s, ratio, bound, ctx["wall"], ctx["wall"] / plan))
    return extra


# A serial table behind a gateway: every Modbus request answered 150 ms after it arrives, one
# at a time. Ten latches of 150 ms each cannot fit a 1 s window, so the station is built as a
# real one would be (docs/protocols.md "The latch FIFO"): the trigger reaches the table's latch
# input as well as the DAQ (--table-latch-input, latch: hardware), the controller keeps each
# latch in its FIFO, and the driver reads a window's ten in one request at its end. A
# zero-distance move is not sent, a move after another (or a zero) does not read the position
# first, and a zero after a settle goes out half a round trip early so that it acts at the
# settle's end. What is left beyond the plan is the link's own: a zero's round trip, half a
# round trip a move (the controller acts halfway), the FIFO read's 50 ms past the window's
# last spacing, and one read at connect. Measured 1.089 x (0.5 s settles, twice) and
# 1.052 x (2 s settles), the runner's station time over the dry run's, on this machine
# with other builds running; the bound is issue 24's 1.10 x.
@case
def modbus_latency_150():
    return run_case("modbus_latency_150", "modbus", "can",
                    ["--modbus-latency-ms", "150", "--table-latch-input"], latch="hardware",
                    forbid_flags=("reading_window",), extra=_within_plan(1.10))


@case
def modbus_latency_150_settle_2s():
    # The same with the real-clock procedure's 2 s settles (tests/data/real-clock/short.yaml).
    return run_case("modbus_latency_150_settle_2s", "modbus", "can",
                    ["--modbus-latency-ms", "150", "--table-latch-input"], latch="hardware",
                    forbid_flags=("reading_window",),
                    procedure=PROCEDURE.replace("settle: 0.5 s", "settle: 2 s"),
                    extra=_within_plan(1.10))


@case
def modbus_latency_150_no_fifo():
    # The same gateway before a controller without the FIFO (registers end at 112): the
    # driver keeps the single-latch registers, one read a trigger; the windows run long for
    # the link's latency and are flagged with it, the values right.
    def cause(ctx):
        msgs = [f["message"] for f in ctx["results"]["flags"] if f["code"] == "reading_window"]
        check(msgs and all("the link's latency" in m for m in msgs),
              "reading_window does not name the link's latency: %r%s" % (msgs, ctx["diag"]))
        return ", reading_window: %s" % msgs[0].split(": ", 2)[-1]
    return run_case("modbus_latency_150_no_fifo", "modbus", "can",
                    ["--modbus-latency-ms", "150", "--table-latch-input", "--modbus-no-fifo"],
                    latch="hardware", expect_flags=("reading_window",), extra=cause)


@case
def modbus_latency_150_no_fc23():
    # The same gateway before a controller without function 23: two round trips a latch; it
    # finishes with the right values, flagged, and slower.
    return run_case("modbus_latency_150_no_fc23", "modbus", "can",
                    ["--modbus-latency-ms", "150", "--modbus-no-fc23"],
                    expect_flags=("reading_window",))


def _no_reading_in_bounce(ctx):
    # The bouncing table is 1 arcsec past its target until it settles; settled it stands on
    # the target exactly, so a reading in the bounce shows in table_deg.
    worst = 0.0
    for r in ctx["rows"]:
        off = abs(float(r["table_deg"]) - float(r["point_deg"])) * 3600.0
        worst = max(worst, off)
        check(off < 0.05, "raw.csv row %r: table_deg is %.3f arcsec off its point: a reading "
              "in the bounce%s" % (r, off, ctx["diag"]))
    return ", table_deg within %.4f arcsec of every point" % worst


@case
def bounce_modbus_no_settle():
    return run_case("bounce_modbus_no_settle", "modbus", "can", ["--in-position-bounce"],
                    procedure=PROCEDURE_NO_SETTLE, extra=_no_reading_in_bounce)


@case
def bounce_line_no_settle():
    return run_case("bounce_line_no_settle", "line", "serial", ["--in-position-bounce"],
                    procedure=PROCEDURE_NO_SETTLE, extra=_no_reading_in_bounce)


def main():
    global BUILD, SOURCE, GYROCAL, LINE_DRIVER
    if len(sys.argv) < 4:
        sys.stderr.write(__doc__.split("\n\n")[1] + "\ncases: %s\n" % " ".join(CASES))
        return 2
    BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    GYROCAL = find_gyrocal(BUILD)
    names = list(CASES) if sys.argv[3:] == ["all"] else sys.argv[3:]
    failed = 0
    for n in names:
        if n.endswith("@stream"):
            n = n[:-len("@stream")]
            LINE_DRIVER = "stream-turntable"
        if n not in CASES:
            sys.stderr.write("unknown case %s\n" % n)
            return 2
        try:
            driver = " (%s)" % LINE_DRIVER if LINE_DRIVER != "serial-turntable" else ""
            print("PASS " + CASES[n]() + driver, flush=True)
        except Failure as e:
            failed += 1
            print("FAIL %s: %s" % (n, e), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
