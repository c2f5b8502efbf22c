#!/usr/bin/python3
"""Self-test of peer_station.py's fault modes with small clients of its own (a pty reader, a
socket client, a Modbus TCP client), not gyrocal's drivers: each case starts a peer, talks the
documented protocol (docs/protocols.md) and checks what a real link would show.

    peer_self_test.py [CASE...]       (no CASE: all of them)

Stdlib only; no build needed. Every wait is bounded.
"""

import errno
import json
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import tty

HERE = os.path.dirname(os.path.abspath(__file__))
PEER = os.path.join(HERE, "peer_station.py")


class Failure(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise Failure(msg)


class Peer:
    def __init__(self, options):
        self.dir = tempfile.mkdtemp(prefix="gyrocal-peer-self-")
        self.err_path = os.path.join(self.dir, "peer.stderr")
        self.err = open(self.err_path, "w")
        self.proc = subprocess.Popen([sys.executable, PEER, "--dir", self.dir] + options,
                                     stdout=subprocess.PIPE, stderr=self.err, text=True)
        r, _, _ = select.select([self.proc.stdout], [], [], 10.0)
        check(r, "peer printed no endpoints")
        self.info = json.loads(self.proc.stdout.readline())

    def stop(self):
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

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        if exc[0] is not None:
            sys.stderr.write("--- peer log ---\n" + self.log())


# --------------------------------------------------------------------------------------------
# Line protocol client


def cks(payload):
    x = 0
    for b in payload.encode():
        x ^= b
    return "%02X" % x


class LineClient:
    def __init__(self, path):
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(self.fd)
        self.buf = b""

    def close(self):
        os.close(self.fd)

    def send(self, payload):
        os.write(self.fd, ("%s*%s\r\n" % (payload, cks(payload))).encode())

    def read_line(self, timeout):
        """A reply payload; None on timeout; raises EOFError on a hang-up."""
        end = time.monotonic() + timeout
        while b"\n" not in self.buf:
            left = end - time.monotonic()
            if left <= 0:
                return None
            r, _, _ = select.select([self.fd], [], [], left)
            if not r:
                continue
            try:
                data = os.read(self.fd, 4096)
            except OSError as e:
                if e.errno == errno.EIO:
                    raise EOFError
                raise
            if not data:
                raise EOFError
            self.buf += data
        line, self.buf = self.buf.split(b"\n", 1)
        payload, cs = line.strip(b"\r").decode().rsplit("*", 1)
        check(cs == cks(payload), "bad checksum on %r" % line)
        return payload

    def ask(self, payload, timeout=1.0):
        self.send(payload)
        reply = self.read_line(timeout)
        check(reply is not None, "no reply to %r" % payload)
        return reply


def reopen(path, timeout):
    """Open path again as a driver does after a hang-up; (client, seconds it took)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        try:
            c = LineClient(path)
            # The old pty's node may still resolve for an instant: a live line answers.
            c.send("IDN?")
            if c.read_line(0.2) is not None:
                return c, time.monotonic() - t0
            c.close()
        except (OSError, EOFError):
            pass
        time.sleep(0.02)
    raise Failure("%s did not come back within %.1f s" % (path, timeout))


def hangup_case(cmd, request, after):
    with Peer(["--line-hangup-on", cmd]) as peer:
        check("line" in peer.info["stable_symlinks"], "line not announced as a stable symlink")
        path = peer.info["line"]
        c = LineClient(path)
        check(c.ask("IDN?").startswith("IDN "), "IDN? unanswered")
        check(c.ask("ZER") == "OK ZER", "ZER refused")
        c.send(request)
        t_sent = time.monotonic()
        try:
            reply = c.read_line(2.0)
            raise Failure("%r answered %r, no hang-up" % (request, reply))
        except EOFError:
            t_hup = time.monotonic() - t_sent
        c.close()
        c, t_back = reopen(path, 5.0)
        down = t_hup + t_back
        # The peer hangs up for 1 s; the reopen polls every 20 ms plus an IDN? round trip.
        check(0.8 <= down <= 1.6, "down for %.2f s, not about 1 s" % down)
        after(c)
        # Once only: the same request again is answered.
        again = c.ask(request)
        check(again.startswith("OK"), "%r after the hang-up answered %r" % (request, again))
        c.close()
        check(peer.log().count("line: hang-up") == 1, "not exactly one hang-up in the log")
        return "hang-up %.3f s after the request, back after %.2f s" % (t_hup, down)


def line_hangup_trg():
    def after(c):
        lat = c.ask("LAT?").split()
        # The trigger was executed before the hang-up: latched under its id.
        check(lat[0] == "LAT" and lat[1] == "7", "LAT? after the hang-up: %r" % lat)
        check(abs(float(lat[2])) < 1e-9, "latched at %s, not at the zero" % lat[2])

    return hangup_case("TRG", "TRG 7", after)


def line_hangup_mvr():
    def after(c):
        # The move started before the hang-up; over 2 s later it has ended (10 deg at 10 deg/s
        # and 120 deg/s^2: 2 x 10/120 s of ramps + (10 - 10^2/120)/10 s of cruise = 1.083 s)
        # and the table rests at +10 deg.
        time.sleep(1.0)
        pos = c.ask("POS?").split()
        check(abs(float(pos[1]) - 10.0) < 1e-9, "POS? after MVR's hang-up: %r" % pos)
        check(int(pos[3], 16) & 0x04, "not in position after the move: %r" % pos)

    return hangup_case("MVR", "MVR 10 10", after)


CASES = {
    "line_hangup_trg": line_hangup_trg,
    "line_hangup_mvr": line_hangup_mvr,
}


def main(argv):
    names = argv or list(CASES)
    failed = 0
    for name in names:
        t0 = time.monotonic()
        try:
            what = CASES[name]()
            print("ok   %-24s %5.1f s  %s" % (name, time.monotonic() - t0, what))
        except Failure as e:
            failed += 1
            print("FAIL %-24s %5.1f s  %s" % (name, time.monotonic() - t0, e))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
