#!/usr/bin/python3
"""Self-test of the vendor controller peers (peer_pi_gcs2.py, peer_smc100.py through
peer_station.py --turntable) with clients of its own, written from the contract in
tests/peers/VENDORS.md, not gyrocal's drivers: every command, the reference move, a move and
its on-target / motion status / state codes against closed-form profile times, each fault
option, the hang-ups and the symlink made again.

    peer_vendor_self_test.py [CASE...]       (no CASE: all of them)

Stdlib only; no build needed. Every wait is bounded.
"""

import errno
import os
import select
import socket
import struct
import sys
import time
import tty

from peer_self_test import SCALE, Failure, LineClient, Peer, SerialClient, check, \
    serial_samples

ACCEL = 120.0  # peer_station.py's default acceleration limit, deg/s^2
K_TRUE, K_NOMINAL = 2768.5, 2768.0  # its default gyro scale factors (counts/deg)


def move_time(d, v, a=ACCEL):
    """Closed form of a trapezoidal (or triangular) move of d degrees from rest to rest."""
    d = abs(d)
    if d >= v * v / a:
        return d / v + v / a
    return 2 * (d / a) ** 0.5


def ramp_left(v, dt, a=ACCEL):
    """Bounds of what is left of a halt's ramp from cruise at v (v^2 / 2a in all: 10.417 deg
    at 50 deg/s) when the position was read at most dt s after the halt was sent, with 0.005
    deg for the position's 6 decimals and rounding."""
    v_left = max(0.0, v - a * dt)
    return v_left * v_left / (2 * a) - 0.005, v * v / (2 * a) + 0.005


# --------------------------------------------------------------------------------------------
# Clients


class Stream:
    """Bytes from a socket or a pty, with a bounded read; EOFError on a hang-up."""

    def __init__(self, sock=None, path=None):
        self.sock = sock
        self.fd = None
        if path:
            self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
            tty.setraw(self.fd)
        self.buf = b""

    def close(self):
        if self.sock:
            self.sock.close()
        else:
            os.close(self.fd)

    def write(self, data):
        if self.sock:
            self.sock.sendall(data)
        else:
            os.write(self.fd, data)

    def fill(self, timeout):
        """Read what comes within timeout; False when nothing did."""
        r, _, _ = select.select([self.sock or self.fd], [], [], max(0.0, timeout))
        if not r:
            return False
        try:
            data = self.sock.recv(4096) if self.sock else os.read(self.fd, 4096)
        except OSError as e:
            if e.errno in (errno.EIO, errno.ECONNRESET):
                raise EOFError
            raise
        if not data:
            raise EOFError
        self.buf += data
        return True

    def quiet(self, timeout):
        """True when nothing at all arrives within timeout."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.buf or self.fill(end - time.monotonic()):
                return False
        return True


class PiClient(Stream):
    """GCS 2.0: a command is a line ended by LF, or one of the single bytes #5, #7, #24; an
    answer ends at an LF not preceded by a space (PIPython gcsmessages.endofanswer)."""

    def send(self, cmd):
        self.write(cmd if isinstance(cmd, bytes) else (cmd + "\n").encode("latin-1"))

    def answer(self, timeout=1.0):
        """The answer's lines without their terminators; None on timeout."""
        end = time.monotonic() + timeout * SCALE
        while True:
            i = 0
            while True:
                j = self.buf.find(b"\n", i)
                if j < 0:
                    break
                if j == 0 or self.buf[j - 1:j] != b" ":
                    raw, self.buf = self.buf[:j + 1], self.buf[j + 1:]
                    return [x.rstrip(" ") for x in raw.decode("latin-1").split("\n")[:-1]]
                i = j + 1
            if not self.fill(end - time.monotonic()) and time.monotonic() >= end:
                return None

    def ask(self, cmd, timeout=1.0):
        self.send(cmd)
        a = self.answer(timeout)
        check(a is not None, "%r unanswered" % (cmd,))
        return a

    def value(self, cmd, axis="1"):
        a = self.ask(cmd)
        check(len(a) == 1 and a[0].startswith(axis + "="), "%r answered %r" % (cmd, a))
        return float(a[0].split("=", 1)[1])

    def err(self):
        return int(self.ask("ERR?")[0])

    def silent(self, cmd):
        """A command without an answer: nothing comes back."""
        self.send(cmd)
        check(self.quiet(0.05), "%r answered %r" % (cmd, self.buf))

    def wait_still(self, timeout):
        """Poll #5 until the axis is at rest; the seconds it took."""
        t0 = time.monotonic()
        while int(self.ask(b"\x05")[0], 16):
            check(time.monotonic() - t0 < timeout * SCALE, "still moving after %.1f s" % timeout)
            time.sleep(0.005)
        return time.monotonic() - t0


def pi_tcp(peer):
    host, port = peer.info["pi_gcs2"].split(":")
    return PiClient(sock=socket.create_connection((host, int(port)), timeout=2.0))


class SmcClient(Stream):
    """SMC100: "1AAxx" CR LF out, "1AA..." CR LF back."""

    def send(self, cmd):
        self.write((cmd + "\r\n").encode("latin-1"))

    def line(self, timeout=1.0):
        end = time.monotonic() + timeout * SCALE
        while b"\r\n" not in self.buf:
            if not self.fill(end - time.monotonic()) and time.monotonic() >= end:
                return None
        raw, self.buf = self.buf.split(b"\r\n", 1)
        return raw.decode("latin-1")

    def ask(self, cmd, timeout=1.0):
        self.send(cmd)
        a = self.line(timeout)
        check(a is not None, "%r unanswered" % cmd)
        prefix = "1" + cmd[1:3].upper()
        check(a.startswith(prefix), "%r answered %r (no %s prefix)" % (cmd, a, prefix))
        return a[len(prefix):]

    def ts(self):
        """(positioner error, state) of 1TS: 4 hex digits and 2 characters."""
        v = self.ask("1TS")
        check(len(v) == 6, "1TS answered %r" % v)
        return int(v[:4], 16), v[4:]

    def te(self):
        return self.ask("1TE")

    def silent(self, cmd):
        self.send(cmd)
        check(self.quiet(0.05), "%r answered %r" % (cmd, self.buf))

    def wait_state(self, states, timeout):
        t0 = time.monotonic()
        while True:
            _, st = self.ts()
            if st in states:
                return st, time.monotonic() - t0
            check(time.monotonic() - t0 < timeout * SCALE, "state %s after %.1f s" % (st, timeout))
            time.sleep(0.005)


def reopen(path, timeout, probe):
    """Open path again after a hang-up until `probe(client)` is answered; (client, seconds)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout * SCALE:
        try:
            c = probe(path)
            if c is not None:
                return c, time.monotonic() - t0
        except (OSError, EOFError):
            pass
        time.sleep(0.02)
    raise Failure("%s did not come back within %.1f s" % (path, timeout))


def gyro_angle(peer):
    """The gyro DAQ's latched angle (deg, from its nominal scale) on the serial link."""
    g = SerialClient(peer.info["serial_gyro"])
    g.send(0x11, struct.pack("<H", 7))
    got = serial_samples(g.frames(0.3))
    g.close()
    check(len(got) == 1 and got[0][3] == 7, "no latched sample: %r" % got)
    return got[0][4] / 1e9


def pi_start(c, vel=None):
    """Servo on, reference move, optional velocity: an axis ready for MOV."""
    c.silent("SVO 1 1")
    c.silent("FRF 1")
    c.wait_still(2.0)
    check(c.value("FRF? 1") == 1, "not referenced after FRF")
    if vel:
        c.silent("VEL 1 %g" % vel)
    check(c.err() == 0, "an error after the start-up")


# --------------------------------------------------------------------------------------------
# PI GCS 2.0


def pi_commands():
    with Peer(["--turntable", "pi-gcs2"]) as peer:
        c = pi_tcp(peer)
        idn = c.ask("*IDN?")
        check(len(idn) == 1 and "Physik Instrumente" in idn[0], "*IDN? answered %r" % idn)
        # Power-on: servo off, not referenced, ready, at rest; a move is refused with 5.
        check(c.value("SVO? 1") == 0 and c.value("FRF? 1") == 0, "servo or reference on")
        check(c.ask(b"\x07") == ["\xb1"] and c.ask(b"\x05") == ["0"], "#7 / #5 at power-on")
        c.silent("MOV 1 10")
        check(c.err() == 5, "MOV unreferenced: not error 5")
        check(c.err() == 0, "ERR? did not reset the error")
        c.silent("FRF 1")
        check(c.err() == 5, "FRF with the servo off: not error 5")
        c.silent("SVO 1 1")
        check(c.value("SVO? 1") == 1, "SVO? not 1 after SVO 1 1")
        # The reference move: 3 deg to the switch at 10 deg/s, #7 B0h (not ready) meanwhile.
        t0 = time.monotonic()
        c.silent("FRF 1")
        check(c.ask(b"\x07") == ["\xb0"], "#7 not B0h during the reference move")
        check(int(c.ask(b"\x05")[0], 16) == 1, "#5 not 1 during the reference move")
        check(c.value("FRF? 1") == 0, "referenced before the reference move ended")
        c.wait_still(2.0)
        t_ref = time.monotonic() - t0
        want = move_time(3.0, 10.0)
        check(want - 0.01 <= t_ref <= want + 0.15 * SCALE, "FRF took %.3f s, not %.3f" % (
            t_ref, want))
        check(c.value("FRF? 1") == 1 and c.ask(b"\x07") == ["\xb1"], "not referenced/ready")
        check(c.value("POS? 1") == 0.0, "not at 0 on the reference switch")
        # VEL, MOV and its on-target time against the closed form.
        c.silent("VEL 1 50")
        check(c.value("VEL? 1") == 50.0, "VEL? not 50")
        t0 = time.monotonic()
        c.silent("MOV 1 30")
        check(c.value("MOV? 1") == 30.0, "MOV? not the target")
        check(c.value("ONT? 1") == 0 and c.ask(b"\x05") == ["1"], "on target while moving")
        while c.value("ONT? 1") != 1:
            check(time.monotonic() - t0 < 3 * SCALE, "never on target")
            time.sleep(0.005)
        t_mov = time.monotonic() - t0
        want = move_time(30.0, 50.0)
        check(want - 0.01 <= t_mov <= want + 0.15 * SCALE, "MOV took %.3f s, not %.3f" % (
            t_mov, want))
        check(c.value("POS? 1") == 30.0 and c.ask(b"\x05") == ["0"], "not at rest at 30")
        check(c.ask("POS?") == ["1=30.0000000"], "POS? without an axis: %r" % c.ask("POS?"))
        # MVR is relative to the target.
        c.silent("MVR 1 -5")
        check(c.value("MOV? 1") == 25.0, "MVR target not 25")
        c.wait_still(2.0)
        check(c.value("POS? 1") == 25.0, "MVR did not reach 25")
        # HLT: a smooth halt; v^2 / 2a = 50^2 / 240 = 10.417 deg of ramp from cruise.
        c.silent("MOV 1 -30")
        time.sleep(0.55)  # past the 0.417 s ramp up: at cruise
        t_h = time.monotonic()
        c.send("HLT 1")  # and at once POS?: the ramp has hardly begun
        p1 = c.value("POS? 1")
        dt = time.monotonic() - t_h
        c.wait_still(1.0)
        p2 = c.value("POS? 1")
        lo, hi = ramp_left(50.0, dt)
        check(lo <= p1 - p2 <= hi, "HLT ramp %.3f deg after POS?, not %.3f..%.3f" % (
            p1 - p2, lo, hi))
        check(c.err() == 10, "HLT did not set error 10")
        check(c.value("MOV? 1") == p2 and c.value("ONT? 1") == 1, "not on target after HLT")
        # STP and #24: abrupt, error 10.
        for stop in ("STP", b"\x18"):
            c.silent("MOV 1 30")
            time.sleep(0.3)
            c.send(stop)
            p1 = c.value("POS? 1")
            time.sleep(0.05)
            p2 = c.value("POS? 1")
            check(abs(p2 - p1) < 0.05 and c.ask(b"\x05") == ["0"], "%r not abrupt" % stop)
            check(c.err() == 10, "%r did not set error 10" % stop)
        # The rest of the queries, the limits and the errors.
        check(c.ask("CST? 1") == ["1=M-060.DG"], "CST?")
        check(c.value("TMN? 1") == -3600 and c.value("TMX? 1") == 3600, "TMN?/TMX?")
        c.silent("MOV 1 3600.5")
        check(c.err() == 7, "MOV beyond TMX: not error 7")
        c.silent("VEL 1 1000")
        check(c.err() == 8, "VEL beyond the limit: not error 8")
        c.silent("POS? 2")
        check(c.err() == 15, "POS? 2: not error 15")
        c.silent("MOV 1 abc")
        check(c.err() == 1, "MOV 1 abc: not error 1")
        c.silent("XYZ 1")
        check(c.err() == 2, "unknown command: not error 2")
        c.silent("#5")  # the two characters, not the control byte: unknown
        check(c.err() == 2, "the text #5 accepted")
        check(c.ask("CSV?") == ["2.0"], "CSV?")
        check(c.value("ACC? 1") == ACCEL, "ACC? not the table's limit")
        # A long move (over 5 s at 50 deg/s), so that it is still under way when ACC comes
        # however loaded the machine: the few degrees to 10 took 0.26 s, which two silent()
        # waits of 50 ms and a busy scheduler could outlast. Then halted, and to 10 deg.
        c.silent("MOV 1 -300")
        c.silent("ACC 1 240")
        check(c.err() == 93, "ACC during a move: not error 93")
        c.send("HLT 1")
        c.wait_still(2.0)
        check(c.err() == 10, "HLT did not set error 10")
        c.silent("MOV 1 10")
        c.wait_still(5.0)
        check(c.value("POS? 1") == 10.0, "not back at 10 deg")
        c.silent("ACC 1 240")
        check(c.value("ACC? 1") == 240.0 and c.err() == 0, "ACC not set")
        # A 10 deg move back at 50 deg/s: 10 / 50 + 50 / 240 = 0.408 s (0.617 at 120).
        t0 = time.monotonic()
        c.silent("MOV 1 0")
        c.wait_still(2.0)
        t_acc = time.monotonic() - t0
        want = move_time(10.0, 50.0, 240.0)
        check(want - 0.01 <= t_acc <= want + 0.15 * SCALE, "MOV at ACC 240 took %.3f s, not "
              "%.3f" % (t_acc, want))
        ver = c.ask("VER?")
        check(len(ver) == 3, "VER? not a 3-line answer: %r" % ver)
        check(c.ask("SAI?") == ["1"], "SAI?")
        # SVO 0 then MOV: error 5; the multi-line answer used the space-LF continuation.
        c.silent("SVO 1 0")
        check(c.value("ONT? 1") == 0, "on target with the servo off")
        c.silent("MOV 1 0")
        check(c.err() == 5, "MOV with the servo off: not error 5")
        c.close()
        return "FRF %.3f s (closed form %.3f), MOV 30 deg %.3f s (%.3f)" % (
            t_ref, move_time(3.0, 10.0), t_mov, move_time(30.0, 50.0))


def pi_pty_gyro():
    """Over the pty, with axis name A; the gyro senses the physical angle; no latch."""
    with Peer(["--turntable", "pi-gcs2", "--pi-axis", "A"]) as peer:
        check("pi_gcs2_pty" in peer.info["stable_symlinks"], "pi_gcs2_pty not stable")
        c = PiClient(path=peer.info["pi_gcs2_pty"])
        check("Physik Instrumente" in c.ask("*IDN?")[0], "*IDN? over the pty")
        c.silent("SVO 1 1")
        check(c.err() == 15, "axis 1 accepted when the axis is A")
        c.silent("SVO A 1")
        c.silent("FRF A")
        c.wait_still(2.0)
        c.silent("VEL A 100")
        c.silent("MOV A 30")
        c.wait_still(2.0)
        check(c.value("POS? A", "A") == 30.0, "not at 30 over the pty")
        # The reference switch is 3 deg from power-on: the gyro sees 33 deg of rotation,
        # scaled by K_true / K_nominal, to one count.
        got = gyro_angle(peer)
        want = 33.0 * K_TRUE / K_NOMINAL
        check(abs(got - want) <= 1.0 / K_NOMINAL, "gyro %.6f deg, not %.6f" % (got, want))
        line = LineClient(peer.info["line"])
        # The table has no latch: the line table's TRG finds nothing to latch (its own reply
        # is peer_turntable.py's), so LAT? has none.
        line.send("TRG 3")
        line.read_line(1.0)
        line.send("LAT?")
        lat = line.read_line(1.0)
        check(lat is not None and lat.startswith("ERR 1"), "a latch on a vendor table: %r" % lat)
        line.close()
        c.close()
        return "gyro %.6f deg after a 30 deg MOV from the switch (3 deg)" % got


def pi_reply_faults():
    with Peer(["--turntable", "pi-gcs2", "--vendor-latency-ms", "100", "--vendor-drop-reply",
               "2", "--vendor-garbage", "5", "--vendor-garbage-reply", "3"]) as peer:
        c = pi_tcp(peer)
        t0 = time.monotonic()
        c.ask("*IDN?")  # reply 1
        t1 = time.monotonic() - t0
        check(0.1 <= t1 <= 0.1 + 0.1 * SCALE, "*IDN? answered after %.3f s, not 0.1" % t1)
        c.send("POS? 1")  # reply 2: lost
        check(c.answer(0.4) is None, "reply 2 not dropped")
        c.send("POS? 1")  # reply 3: 5 garbage bytes, then the answer
        a = c.answer(1.0)
        check(a is not None and len(a) == 1 and len(a[0]) == 5 + len("1=0.0000000")
              and a[0].endswith("1=0.0000000") and "\n" not in a[0][:5], "reply 3: %r" % a)
        check(c.ask("POS? 1") == ["1=0.0000000"], "reply 4 not clean")
        c.close()
        check("reply #2 dropped" in peer.log(), "the drop not logged")
        return "latency %.3f s, reply 2 dropped, 5 bytes before reply 3" % t1


def pi_following_error():
    with Peer(["--turntable", "pi-gcs2", "--vendor-following-error-at-move", "2"]) as peer:
        c = pi_tcp(peer)
        pi_start(c, vel=30)
        c.silent("MOV 1 10")  # move 1: normal
        c.wait_still(2.0)
        c.silent("MOV 1 40")  # move 2: stops half way, at 25 deg
        c.wait_still(3.0)
        p = c.value("POS? 1")
        # The timer fires within a few ms (50 ms allowed); at 30 deg/s, 0.03 deg a ms.
        check(abs(p - 25.0) <= 30.0 * 0.05 * SCALE, "stopped at %.3f, not half way (25)" % p)
        check(c.err() == 1024, "not error 1024")
        check(c.value("SVO? 1") == 0 and c.value("ONT? 1") == 0, "servo on / on target")
        c.silent("MOV 1 0")
        check(c.err() == 5, "MOV after the motion error: not error 5")
        c.silent("SVO 1 1")
        c.silent("MOV 1 0")
        c.wait_still(2.0)
        check(c.value("POS? 1") == 0.0 and c.err() == 0, "no recovery with SVO 1 1")
        c.close()
        return "move 2 stopped at %.3f deg, ERR? 1024, servo off" % p


def pi_hangup_tcp():
    with Peer(["--turntable", "pi-gcs2", "--vendor-hangup-on", "MOV"]) as peer:
        c = pi_tcp(peer)
        pi_start(c, vel=100)
        c.send("MOV 1 20")
        t0 = time.monotonic()
        try:
            while not c.fill(1.0):
                pass
            raise Failure("MOV answered %r, no hang-up" % c.buf)
        except EOFError:
            pass
        c.close()

        def probe(_):
            p = pi_tcp(peer)
            p.send("*IDN?")
            if p.answer(0.2) is None:
                p.close()
                return None
            return p
        c, t_back = reopen(None, 3.0, probe)
        down = time.monotonic() - t0
        check(0.9 <= down <= 1.0 + 0.5 * SCALE, "down %.2f s, not about 1" % down)
        # The MOV was executed before the link dropped.
        check(c.value("MOV? 1") == 20.0, "MOV not executed")
        c.wait_still(2.0)
        check(c.value("POS? 1") == 20.0, "not at 20")
        c.silent("MOV 1 0")  # once only
        check(c.err() == 0, "the second MOV refused")
        c.close()
        return "connection dropped after MOV, connects refused %.2f s" % down


def pi_hangup_pty():
    with Peer(["--turntable", "pi-gcs2", "--vendor-hangup-on", "POS?:2"]) as peer:
        path = peer.info["pi_gcs2_pty"]
        c = PiClient(path=path)
        c.ask("POS? 1")
        c.send("POS? 1")
        t0 = time.monotonic()
        try:
            a = c.answer(2.0)
            raise Failure("POS? #2 answered %r, no hang-up" % a)
        except EOFError:
            pass
        c.close()
        check(not os.path.exists(path), "the symlink stayed while the pty is down")

        def probe(p):
            cl = PiClient(path=p)
            cl.send("*IDN?")
            if cl.answer(0.2) is None:
                cl.close()
                return None
            return cl
        c, _ = reopen(path, 3.0, probe)
        down = time.monotonic() - t0
        check(0.8 <= down <= 1.0 + 0.6 * SCALE, "down %.2f s, not about 1" % down)
        check(c.ask("POS? 1") == ["1=0.0000000"], "POS? after the hang-up")
        c.close()
        return "pty gone after POS? #2, symlink back after %.2f s" % down


# --------------------------------------------------------------------------------------------
# Newport SMC100


def smc_commands():
    with Peer(["--turntable", "smc100"]) as peer:
        check("smc100" in peer.info["stable_symlinks"], "smc100 not a stable symlink")
        c = SmcClient(path=peer.info["smc100"])
        check(c.ask("1ID?") == "URS100BCC", "1ID?")
        check(c.ask("1VE").split()[0] == "SMC100CC", "1VE")
        check(c.ts() == (0, "0A"), "not NOT REFERENCED from RESET at power-on")
        c.silent("1PA10")
        check(c.te() == "H" and c.te() == "@", "PA when not referenced: not H, then @")
        # Homing: 1E, then 32, 3 deg at 10 deg/s.
        t0 = time.monotonic()
        c.silent("1OR")
        check(c.ts()[1] == "1E", "not HOMING after 1OR")
        c.silent("1OR")
        check(c.te() == "E", "OR during the home search: not E")
        st, _ = c.wait_state(("32",), 2.0)
        t_home = time.monotonic() - t0
        want = move_time(3.0, 10.0)
        check(want - 0.01 <= t_home <= want + 0.15 * SCALE, "home search %.3f s, not %.3f" % (
            t_home, want))
        check(float(c.ask("1TP")) == 0.0, "not at 0 after homing")
        c.silent("1OR")
        check(c.te() == "K", "OR in READY: not K")
        # VA, AC and a move: 28 then 33, against the closed form.
        c.silent("1VA50")
        check(float(c.ask("1VA?")) == 50.0 and float(c.ask("1AC?")) == ACCEL, "VA?/AC?")
        t0 = time.monotonic()
        c.silent("1PA30")
        check(c.ts()[1] == "28", "not MOVING after PA")
        c.silent("1PA5")
        check(c.te() == "M", "PA while moving: not M")
        c.wait_state(("33",), 2.0)
        t_mov = time.monotonic() - t0
        want = move_time(30.0, 50.0)
        check(want - 0.01 <= t_mov <= want + 0.15 * SCALE, "PA took %.3f s, not %.3f" % (
            t_mov, want))
        check(float(c.ask("1TP")) == 30.0 and float(c.ask("1PA?")) == 30.0, "not at 30")
        c.silent("1PR-5")
        c.wait_state(("33",), 2.0)
        check(float(c.ask("1TP")) == 25.0, "PR -5 not at 25")
        # ST: decelerates at AC; 50^2 / 240 = 10.417 deg of ramp from cruise.
        c.silent("1PA-30")
        time.sleep(0.55)
        t_h = time.monotonic()
        c.send("1ST")  # and at once TP: the ramp has hardly begun
        p1 = float(c.ask("1TP"))
        dt = time.monotonic() - t_h
        c.wait_state(("33",), 1.0)
        p2 = float(c.ask("1TP"))
        lo, hi = ramp_left(50.0, dt)
        check(lo <= p1 - p2 <= hi, "ST ramp %.3f deg after TP, not %.3f..%.3f" % (
            p1 - p2, lo, hi))
        check(float(c.ask("1TH")) == p2, "TH not the stop point")
        # AC changes the profile: 10 deg at 50 deg/s takes 10 / 50 + 50 / 240 = 0.408 s at
        # 240 deg/s^2 (0.617 s at 120).
        c.silent("1AC240")
        check(float(c.ask("1AC?")) == 240.0, "AC not set")
        t0 = time.monotonic()
        c.silent("1PR10")
        c.wait_state(("33",), 2.0)
        t_acc = time.monotonic() - t0
        want = move_time(10.0, 50.0, 240.0)
        check(want - 0.01 <= t_acc <= want + 0.15 * SCALE, "PR at AC 240 took %.3f s, not "
              "%.3f" % (t_acc, want))
        c.silent("1AC120")
        # DISABLE and back.
        c.silent("1MM0")
        check(c.ts()[1] == "3C", "not DISABLE from READY")
        c.silent("1PA0")
        check(c.te() == "J", "PA in DISABLE: not J")
        c.silent("1MM1")
        check(c.ts()[1] == "34", "not READY from DISABLE")
        # Soft limits.
        check(float(c.ask("1SL?")) == -3600 and float(c.ask("1SR?")) == 3600, "SL?/SR?")
        c.silent("1SR10")
        check(float(c.ask("1SR?")) == 10.0, "SR not set")
        c.silent("1PA20")
        check(c.te() == "C", "PA beyond SR: not C")
        c.silent("1PR100")
        check(c.te() == "G", "PR beyond SR: not G")
        c.silent("1SL5")
        check(c.te() == "C", "a positive SL accepted")
        # Syntax: blanks and case ignored, other addresses silent, unknown codes A.
        c.send("1 t s")
        check(c.line() == "1TS000034", "blanks / case not ignored")
        c.silent("2TS")
        c.silent("1XX")
        check(c.te() == "A", "unknown command: not A")
        c.write(b"1TS\n")  # LF without CR: not a command
        check(c.quiet(0.05), "a bare LF executed a command")
        # Reset: rebooting, then NOT REFERENCED from RESET.
        c.silent("1RS")
        time.sleep(0.4)
        check(c.ts() == (0, "0A"), "not 0A after RS")
        c.close()
        return "OR %.3f s (closed form %.3f), PA 30 deg %.3f s (%.3f)" % (
            t_home, move_time(3.0, 10.0), t_mov, move_time(30.0, 50.0))


def smc_start(c, va):
    c.silent("1OR")
    c.wait_state(("32",), 2.0)
    c.silent("1VA%g" % va)
    check(c.te() == "@", "an error after the start-up")


def smc_following_error():
    with Peer(["--turntable", "smc100", "--vendor-following-error-at-move", "1"]) as peer:
        c = SmcClient(path=peer.info["smc100"])
        smc_start(c, 30)
        c.silent("1PA30")
        st, _ = c.wait_state(("3D", "33"), 3.0)
        err, _ = c.ts()
        p = float(c.ask("1TP"))
        check(st == "3D" and err == 0x0020, "TS %04X%s, not 00203D" % (err, st))
        check(abs(p - 15.0) <= 30.0 * 0.05 * SCALE, "stopped at %.3f, not half way (15)" % p)
        c.silent("1PA0")
        check(c.te() == "J", "PA in DISABLE: not J")
        c.silent("1MM1")
        check(c.ts() == (0, "34"), "MM1 did not clear the error")
        c.silent("1PA0")
        c.wait_state(("33",), 2.0)
        check(float(c.ask("1TP")) == 0.0, "no recovery")
        c.close()
        return "move 1 stopped at %.3f deg, TS 00203D" % p


def smc_reply_faults():
    with Peer(["--turntable", "smc100", "--vendor-latency-ms", "100", "--vendor-drop-reply",
               "2", "--vendor-garbage", "5", "--vendor-garbage-reply", "3"]) as peer:
        c = SmcClient(path=peer.info["smc100"])
        t0 = time.monotonic()
        c.ask("1TS")
        t1 = time.monotonic() - t0
        check(0.1 <= t1 <= 0.1 + 0.1 * SCALE, "1TS answered after %.3f s, not 0.1" % t1)
        c.send("1TP")
        check(c.line(0.4) is None, "reply 2 not dropped")
        c.send("1TP")
        a = c.line(1.0)
        check(a is not None and len(a) == 5 + len("1TP0.000000") and a.endswith("1TP0.000000"),
              "reply 3: %r" % a)
        check(c.ask("1TS") == "00000A", "reply 4 not clean")
        c.close()
        return "latency %.3f s, reply 2 dropped, 5 bytes before reply 3" % t1


def smc_hangup():
    with Peer(["--turntable", "smc100", "--vendor-hangup-on", "PA"]) as peer:
        path = peer.info["smc100"]
        c = SmcClient(path=path)
        smc_start(c, 100)
        c.send("1PA20")
        t0 = time.monotonic()
        try:
            while not c.fill(1.0):
                pass
            raise Failure("1PA20 answered %r, no hang-up" % c.buf)
        except EOFError:
            pass
        c.close()
        check(not os.path.exists(path), "the symlink stayed while the pty is down")

        def probe(p):
            cl = SmcClient(path=p)
            cl.send("1TS")
            if cl.line(0.2) is None:
                cl.close()
                return None
            return cl
        c, _ = reopen(path, 3.0, probe)
        down = time.monotonic() - t0
        check(0.8 <= down <= 1.0 + 0.6 * SCALE, "down %.2f s, not about 1" % down)
        c.wait_state(("33",), 2.0)
        check(float(c.ask("1TP")) == 20.0, "PA not executed before the hang-up")
        c.close()
        return "pty gone after 1PA20 (executed), symlink back after %.2f s" % down


CASES = {
    "pi_commands": pi_commands,
    "pi_pty_gyro": pi_pty_gyro,
    "pi_reply_faults": pi_reply_faults,
    "pi_following_error": pi_following_error,
    "pi_hangup_tcp": pi_hangup_tcp,
    "pi_hangup_pty": pi_hangup_pty,
    "smc_commands": smc_commands,
    "smc_following_error": smc_following_error,
    "smc_reply_faults": smc_reply_faults,
    "smc_hangup": smc_hangup,
}


def main(argv):
    names = argv or list(CASES)
    failed = 0
    for name in names:
        t0 = time.monotonic()
        try:
            what = CASES[name]()
            print("ok   %-20s %5.1f s  %s" % (name, time.monotonic() - t0, what), flush=True)
        except Exception as e:  # a Failure, or a client's error: the case failed, say why
            failed += 1
            why = str(e) if isinstance(e, Failure) else "%s: %s" % (type(e).__name__, e)
            print("FAIL %-20s %5.1f s  %s" % (name, time.monotonic() - t0, why), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
