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
# Upper bounds on waits stretch with the suite's scale (sanitizer builds run slower); the
# lower bounds are the faults' own figures and do not.
TRACE = ["--trace"] if os.environ.get("PEER_TRACE") else []
SCALE = float(os.environ.get("GYROCAL_TEST_TIME_SCALE", "1"))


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


def hangup_case(cmd, request, after, before=None, options=()):
    with Peer(["--line-hangup-on", cmd] + list(options)) as peer:
        check("line" in peer.info["stable_symlinks"], "line not announced as a stable symlink")
        path = peer.info["line"]
        c = LineClient(path)
        check(c.ask("IDN?").startswith("IDN "), "IDN? unanswered")
        check(c.ask("ZER") == "OK ZER", "ZER refused")
        if before:
            before(c)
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
        check(0.8 <= down <= 1.0 + 0.6 * SCALE, "down for %.2f s, not about 1 s" % down)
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


def tgt(c):
    reply = c.ask("TGT?").split()
    check(reply[0] == "TGT" and len(reply) == 2, "TGT? answered %r" % reply)
    return float(reply[1])


def line_hangup_trg_lost():
    def before(c):
        check(c.ask("TRG 3") == "OK TRG 3", "TRG 3 refused")

    def after(c):
        # Lost with the line: the last latch is still trigger 3's.
        lat = c.ask("LAT?").split()
        check(lat[:2] == ["LAT", "3"], "LAT? after a lost TRG 7: %r" % lat)

    return hangup_case("TRG:2", "TRG 7", after, before, ["--line-hangup-lost"])


def line_hangup_mvr_lost():
    def after(c):
        time.sleep(1.0)
        check(tgt(c) == 0.0, "target moved by a lost MVR")
        pos = c.ask("POS?").split()
        check(float(pos[1]) == 0.0, "the table moved on a lost MVR: %r" % pos)

    return hangup_case("MVR", "MVR 10 10", after, None, ["--line-hangup-lost"])


def expect_hangup(c, request):
    c.send(request)
    try:
        reply = c.read_line(2.0)
        raise Failure("%r answered %r, no hang-up" % (request, reply))
    except EOFError:
        c.close()


def line_hangup_twice():
    """--line-hangup-on given twice: each hangs up once, at its own request."""
    with Peer(["--line-hangup-on", "TRG:2", "--line-hangup-on", "MVR"] + TRACE) as peer:
        path = peer.info["line"]
        c = LineClient(path)
        check(c.ask("TRG 1") == "OK TRG 1", "the first TRG not answered")
        expect_hangup(c, "TRG 2")
        c, _ = reopen(path, 5.0)
        check(c.ask("LAT?").split()[:2] == ["LAT", "2"], "TRG 2 not latched")
        expect_hangup(c, "MVR 1 10")
        c, _ = reopen(path, 5.0)
        check(tgt(c) == 1.0, "the MVR not accepted")
        check(c.ask("TRG 3") == "OK TRG 3", "TRG 3 not answered")
        c.close()
        n = peer.log().count("line: hang-up")
        check(n == 2, "%d hang-ups in the log, not 2" % n)
        return "TRG 2 and the first MVR each hung up once; TRG 1 and TRG 3 answered"


def line_tgt():
    with Peer([]) as peer:
        c = LineClient(peer.info["line"])
        check(tgt(c) == 0.0, "TGT? at power-on not 0")
        check(c.ask("MOV 12.5 100") == "OK MOV", "MOV refused")
        check(tgt(c) == 12.5, "TGT? after MOV 12.5")
        check(c.ask("MOV 1 1000").startswith("ERR 5"), "MOV above the rate limit accepted")
        check(tgt(c) == 12.5, "a refused MOV changed the target")
        # Wait for the move's end before MVR: 12.5 deg at 120 deg/s^2 never reaches 100 deg/s
        # (that takes 100^2/120 = 83 deg), a triangle of 2 sqrt(12.5/120) = 0.645 s.
        while int(c.ask("POS?").split()[3], 16) & 0x02:
            time.sleep(0.05)
        check(c.ask("MVR -2.5 100") == "OK MVR", "MVR refused")
        check(tgt(c) == 10.0, "TGT? after MVR -2.5 from 12.5")
        while int(c.ask("POS?").split()[3], 16) & 0x02:
            time.sleep(0.05)
        check(c.ask("ZER") == "OK ZER" and tgt(c) == 0.0, "TGT? after a zero not 0")
        c.close()
    with Peer(["--line-no-tgt"]) as peer:
        c = LineClient(peer.info["line"])
        check(c.ask("TGT?").startswith("ERR 4"), "--line-no-tgt answered TGT?")
        c.close()
    return "0 at power-on, the accepted MOV's and MVR's target, 0 after ZER; ERR 4 without it"


def line_hangup_mvr():
    def before(c):
        check(tgt(c) == 0.0, "TGT? before the MVR not 0")

    def after(c):
        check(tgt(c) == 10.0, "TGT? after the MVR's hang-up not 10")
        # The move started before the hang-up; over 2 s later it has ended (10 deg at 10 deg/s
        # and 120 deg/s^2: 2 x 10/120 s of ramps + (10 - 10^2/120)/10 s of cruise = 1.083 s)
        # and the table rests at +10 deg.
        time.sleep(1.0)
        pos = c.ask("POS?").split()
        check(abs(float(pos[1]) - 10.0) < 1e-9, "POS? after MVR's hang-up: %r" % pos)
        check(int(pos[3], 16) & 0x04, "not in position after the move: %r" % pos)

    return hangup_case("MVR", "MVR 10 10", after, before)


# --------------------------------------------------------------------------------------------
# Modbus TCP client


class ModbusClient:
    def __init__(self, port):
        self.sock = socket.create_connection(("127.0.0.1", port), timeout=5.0)
        self.tid = 0

    def close(self):
        self.sock.close()

    def send(self, pdu):
        self.tid = (self.tid + 1) & 0xFFFF
        self.sock.sendall(struct.pack(">HHHB", self.tid, 0, len(pdu) + 1, 1) + pdu)
        return self.tid

    def recv(self):
        def exact(n):
            buf = b""
            while len(buf) < n:
                chunk = self.sock.recv(n - len(buf))
                check(chunk, "Modbus connection closed")
                buf += chunk
            return buf

        tid, _, length, _ = struct.unpack(">HHHB", exact(7))
        return tid, exact(length - 1)

    def call(self, pdu):
        tid = self.send(pdu)
        rtid, reply = self.recv()
        check(rtid == tid, "transaction id %d answered %d" % (tid, rtid))
        check(not reply[0] & 0x80, "exception %r" % reply)
        return reply

    def read(self, addr, count):
        reply = self.call(struct.pack(">BHH", 3, addr, count))
        return list(struct.unpack(">%dH" % count, reply[2:]))

    def exception(self, pdu):
        """The exception code a request is answered with (None: accepted)."""
        self.send(pdu)
        _, reply = self.recv()
        return reply[1] if reply[0] & 0x80 else None

    def rw23(self, raddr, rcount, waddr, words):
        reply = self.call(struct.pack(">BHHHHB", 23, raddr, rcount, waddr, len(words),
                                      2 * len(words)) + struct.pack(">%dH" % len(words), *words))
        check(reply[0] == 23 and reply[1] == 2 * rcount, "function 23 reply %r" % reply[:2])
        return list(struct.unpack(">%dH" % rcount, reply[2:]))

    def write_block(self, addr, words):
        self.call(struct.pack(">BHHB", 16, addr, len(words), 2 * len(words))
                  + struct.pack(">%dH" % len(words), *words))


def f64(words):
    return struct.unpack(">d", struct.pack(">4H", *words))[0]


def f64_words(x):
    return list(struct.unpack(">4H", struct.pack(">d", x)))


def modbus_latency():
    lat = 0.150
    with Peer(["--modbus-latency-ms", "150"]) as peer:
        c = ModbusClient(peer.info["modbus_port"])
        t0 = time.monotonic()
        for _ in range(4):
            c.read(0, 37)
        one = (time.monotonic() - t0) / 4
        check(lat <= one <= lat + 0.1 * SCALE, "a read took %.3f s, not 0.150 s" % one)
        # One at a time: two connections asking at once get their replies 150 ms apart.
        d = ModbusClient(peer.info["modbus_port"])
        t0 = time.monotonic()
        c.send(struct.pack(">BHH", 3, 0, 1))
        d.send(struct.pack(">BHH", 3, 0, 1))
        c.recv()
        d.recv()
        both = time.monotonic() - t0
        check(2 * lat <= both <= 2 * lat + 0.15 * SCALE, "two requests at once took %.3f s" % both)
        # The controller acts halfway: a latch (command 9) written and at once a read of
        # 0..36; the read is executed one round trip after the latch, so time_s (27..30)
        # - latch_time_s (23..26) = 0.150 s plus the client's turn-around.
        ack = c.read(16, 1)[0]
        seq = (ack % 65535) + 1
        c.write_block(100, f64_words(0.0) + f64_words(0.0) + [0, 9, seq, 0, 42])
        regs = c.read(0, 37)
        check(regs[16] == seq and regs[15] == 0, "latch not acknowledged: %r" % regs[15:19])
        check((regs[17] << 16 | regs[18]) == 42, "latch trigger id %r" % regs[17:19])
        gap = f64(regs[27:31]) - f64(regs[23:27])
        check(lat <= gap <= lat + 0.1 * SCALE, "latch to read %.3f s, not 0.150 s" % gap)
        c.close()
        d.close()
        return "a read %.3f s, two at once %.3f s, latch to read %.3f s" % (one, both, gap)


# --------------------------------------------------------------------------------------------
# CAN client on the unix carrier


def can_frame(can_id, data):
    return struct.pack("<IB3x", can_id, len(data)) + bytes(data).ljust(8, b"\0")


def can_decode(fr):
    can_id, dlc = struct.unpack("<IB", fr[:5])
    return can_id, fr[8:8 + dlc]


class CanClient:
    def __init__(self, path):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.sock.connect(path)
        self.eof = False

    def close(self):
        self.sock.close()

    def send(self, can_id, data):
        self.sock.send(can_frame(can_id, data))

    def frames(self, duration):
        """Every frame received within duration seconds: [(id, data)]; at the end of the
        connection, those before it (and eof is set)."""
        out = []
        end = time.monotonic() + duration
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return out
            r, _, _ = select.select([self.sock], [], [], left)
            if r:
                fr = self.sock.recv(64)
                if not fr:
                    self.eof = True
                    return out
                out.append(can_decode(fr))

    def pending(self):
        """What waits in the receive queue now, read without blocking."""
        out = []
        while True:
            try:
                out.append(can_decode(self.sock.recv(64, socket.MSG_DONTWAIT)))
            except BlockingIOError:
                return out


def samples_a(frames):
    """(counter, seq, status, trigger) of every sample A frame (0x181)."""
    return [struct.unpack("<IBBH", d) for i, d in frames if i == 0x181]


def can_stream_unasked():
    hz = 1000
    with Peer(["--can-stream-hz", str(hz)]) as peer:
        c = CanClient(peer.info["can"])
        t0 = time.monotonic()
        got = c.frames(1.0)
        span = time.monotonic() - t0
        a = samples_a(got)
        check(all(st == 0x02 and trig == 0 for _, _, st, trig in a), "not all streamed")
        # Read at once, nothing lost: 1000 Hz within 20 % (the peer is on a shared machine),
        # every sequence number in order (mod 256), B frames as many as A frames.
        rate = len(a) / span
        check(0.8 * hz <= rate <= 1.2 * hz, "streamed at %.0f Hz, not 1000" % rate)
        steps = {(a[i + 1][1] - a[i][1]) % 256 for i in range(len(a) - 1)}
        check(steps == {1}, "sequence steps %r while read at once" % steps)
        check(sum(1 for i, _ in got if i == 0x281) in (len(a) - 1, len(a)), "A/B mismatch")
        # The bounded queue: 1 s unread, then what waits is the queue's capacity, and the
        # sequence jumps where the DAQ dropped what found it full.
        time.sleep(1.0)
        queued = c.pending()
        qa = samples_a(queued)
        check(0 < len(queued) < 0.5 * 2 * hz, "%d frames queued after 1 s unread" % len(queued))
        fresh = samples_a(c.frames(0.05))
        check(fresh, "the stream stopped when the queue was full")
        # The gap lies where the queue was full: between the queued frames and the fresh
        # ones, or inside the queued ones when the DAQ refilled it while they were read.
        seqs = [x[1] for x in qa + fresh]
        lost = max((seqs[i + 1] - seqs[i]) % 256 for i in range(len(seqs) - 1))
        check(lost > 1, "no gap after the full queue (largest sequence step %d)" % lost)
        # The documented stream stop (0x601 [3]) is answered [3, 0] and nothing streamed
        # follows the reply; a SYNC then latches one sample under its id, A and B alike.
        c.send(0x601, [3])
        before = []
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            fr = c.frames(0.05)
            if (0x581, bytes([3, 0])) in fr:
                before += fr[:fr.index((0x581, bytes([3, 0])))]
                after = fr[fr.index((0x581, bytes([3, 0]))) + 1:]
                break
            before += fr
        else:
            raise Failure("stream stop unanswered")
        after += c.frames(0.5)
        check(not samples_a(after), "%d streamed samples after the stop's reply"
              % len(samples_a(after)))
        c.send(0x080, struct.pack("<H", 9))
        lat = c.frames(0.3)
        la = samples_a(lat)
        b = [d for i, d in lat if i == 0x281]
        check(len(la) == 1 and la[0][2] == 0x01 and la[0][3] == 9, "SYNC answered %r" % la)
        check(len(b) == 1 and b[0][7] == la[0][1], "B frame %r for A %r" % (b, la))
        c.close()
        # A reconnect finds the DAQ as it was left: stopped.
        c = CanClient(peer.info["can"])
        check(not samples_a(c.frames(0.5)), "streaming again after a reconnect")
        c.close()
        check("receiver queue full" in peer.log(), "the peer logged no lost frames")
        return ("%.0f Hz read at once; after 1 s unread %d frames queued (about the bound), "
                "a sequence jump of %d (mod 256)" % (rate, len(queued), lost))


def in_position_bounce():
    with Peer(["--in-position-bounce"]) as peer:
        c = LineClient(peer.info["line"])
        check(c.ask("ZER") == "OK ZER", "ZER refused")
        check(c.ask("MOV 10 10") == "OK MOV", "MOV refused")
        # Poll POS? as fast as the line answers through the move's end (1.083 s, see
        # line_hangup_mvr) and 0.6 s beyond.
        trace = []  # (sent, received, position, status): the peer read it in between
        t0 = time.monotonic()
        while time.monotonic() - t0 < 1.8:
            sent = time.monotonic()
            pos = c.ask("POS?").split()
            trace.append((sent, time.monotonic(), float(pos[1]), int(pos[3], 16)))
        first = next(i for i, x in enumerate(trace) if not x[3] & 0x02)
        check(all(not x[3] & 0x02 for x in trace[first:]), "moving again after the end")
        # Phases of the in-position bit after the profile's end: set, cleared, set for good;
        # each phase [index of its first poll, its angles past the target in arcsec].
        phases = []
        for i in range(first, len(trace)):
            bit = bool(trace[i][3] & 0x04)
            if not phases or phases[-1][0] != bit:
                phases.append([bit, i, set()])
            phases[-1][2].add(round((trace[i][2] - 10.0) * 3600, 3))  # POS? has 9 decimals
        check([ph[0] for ph in phases] == [True, False, True],
              "in-position phases %r" % [(ph[0], ph[1]) for ph in phases])

        def between(a, b):
            """The bounds of the time from the edge at poll a to the edge at poll b: each
            edge lies between the previous poll's sending and its own poll's reply."""
            return trace[b - 1][0] - trace[a][1], trace[b][1] - trace[a - 1][0]

        i_in, i_out, i_set = phases[0][1], phases[1][1], phases[2][1]
        lo, hi = between(i_in, i_out)
        check(lo - 0.002 <= 0.050 <= hi + 0.002, "in position for %.3f..%.3f s, not 0.050"
              % (lo, hi))
        lo2, hi2 = between(i_out, i_set)
        check(lo2 - 0.002 <= 0.300 <= hi2 + 0.002, "out of position for %.3f..%.3f s, not "
              "0.300" % (lo2, hi2))
        # The angle: 1 arcsec past the target through the bounce, on it once settled.
        check(phases[0][2] == {1.0} and phases[1][2] == {1.0},
              "angle during the bounce (arcsec past the target) %r, %r"
              % (phases[0][2], phases[1][2]))
        check(phases[2][2] == {0.0}, "angle once settled %r" % phases[2][2])
        # The Modbus view is the same table: in position, on the target.
        m = ModbusClient(peer.info["modbus_port"])
        regs = m.read(0, 37)
        check(regs[0] & 0x04 and f64(regs[2:6]) == 10.0, "Modbus after settling: %r" % regs[:6])
        m.close()
        c.close()
        return ("in position %.3f..%.3f s, out %.3f..%.3f s (%d polls), 1 arcsec past until "
                "settled" % (lo, hi, lo2, hi2, len(trace)))


def block(code, seq, target=0.0, rate=0.0, pointing=0, trigger=0):
    """Registers 100..112: the whole command block."""
    return (f64_words(target) + f64_words(rate)
            + [pointing, code, seq, trigger >> 16, trigger & 0xFFFF])


def modbus_fc23():
    with Peer([]) as peer:
        c = ModbusClient(peer.info["modbus_port"])
        seq = c.read(16, 1)[0] % 65535 + 1
        # A latch in one round trip: the reply is the state after the command.
        r = c.rw23(0, 31, 100, block(9, seq, trigger=70001))
        check(r[16] == seq and r[15] == 0, "ack %d result %d, not %d, 0" % (r[16], r[15], seq))
        check((r[17] << 16 | r[18]) == 70001, "latch id %r, not 70001" % r[17:19])
        check(f64(r[19:23]) == f64(r[2:6]) == 0.0, "latched %g at position %g"
              % (f64(r[19:23]), f64(r[2:6])))
        dt = f64(r[27:31]) - f64(r[23:27])
        check(0.0 <= dt < 0.001, "time_s - latch_time_s = %g s, not the same instant" % dt)
        check(r[0] & 0x04, "status %04X: not in position at rest" % r[0])
        # A retry of the same request executes nothing: the latch keeps its time.
        time.sleep(0.05)
        again = c.rw23(0, 31, 100, block(9, seq, trigger=70001))
        check(again[23:27] == r[23:27], "a retry latched again")
        check(f64(again[27:31]) - f64(r[27:31]) >= 0.05, "time_s did not move on")
        # A move in one round trip: accepted, target_deg set, moving at once.
        seq = seq % 65535 + 1
        r = c.rw23(0, 31, 100, block(1, seq, target=5.0, rate=10.0))
        check(r[16] == seq and r[15] == 0 and f64(r[10:14]) == 5.0,
              "move: ack %d result %d target %g" % (r[16], r[15], f64(r[10:14])))
        check(r[0] & 0x02 and not r[0] & 0x04, "status %04X right after a move" % r[0])
        # Refusals, each writing nothing: a write outside 100..112 (02), a read past 227 (the
        # latch FIFO's last entry: 02), a read of 126 (03), a byte count that is not 2 x the
        # write quantity (03).
        before = c.read(100, 13)
        w = struct.pack(">13H", *block(9, seq % 65535 + 1, trigger=5))
        head = ">BHHHHB"
        cases = [(struct.pack(head, 23, 0, 31, 99, 14, 28) + b"\0\0" + w, 2),
                 (struct.pack(head, 23, 220, 14, 100, 13, 26) + w, 2),
                 (struct.pack(head, 23, 0, 126, 100, 13, 26) + w, 3),
                 (struct.pack(head, 23, 0, 31, 100, 13, 24) + w, 3)]
        for pdu, code in cases:
            got = c.exception(pdu)
            check(got == code, "exception %r, not %d, for %r" % (got, code, pdu[:10].hex()))
        check(c.read(100, 13) == before and c.read(16, 1)[0] == seq,
              "a refused function 23 wrote something")
        c.close()
    with Peer(["--modbus-no-fc23"]) as peer:
        c = ModbusClient(peer.info["modbus_port"])
        check(c.exception(struct.pack(">BHHHHB", 23, 0, 31, 100, 13, 26)
                          + struct.pack(">13H", *block(9, 1, trigger=1))) == 1,
              "--modbus-no-fc23 accepted function 23")
        check(c.read(16, 1) == [0], "--modbus-no-fc23 executed the block")
        c.close()
    with Peer(["--modbus-latency-ms", "150"]) as peer:
        c = ModbusClient(peer.info["modbus_port"])
        t0 = time.monotonic()
        for i in range(4):
            c.rw23(0, 31, 100, block(9, i + 1, trigger=i + 1))
        per = (time.monotonic() - t0) / 4
        check(0.150 <= per <= 0.150 + 0.1 * SCALE, "a latch behind the gateway took %.3f s" % per)
        c.close()
    return "latch and move in one round trip, 4 refusals, exception 01 without it, " \
           "%.3f s a latch at 150 ms" % per


def modbus_fc23_bounce():
    """A latch during the bounce shows bit 2 as it is then; after the settle, on target."""
    with Peer(["--in-position-bounce"]) as peer:
        c = ModbusClient(peer.info["modbus_port"])
        seq = 1
        c.rw23(0, 31, 100, block(1, seq, target=2.0, rate=10.0))
        # 2 deg at 10 deg/s, 120 deg/s^2: 2/10 + 10/120 = 0.283 s; the bounce then ends at
        # 0.633 s. Latch every ~10 ms from 0.2 s to 0.9 s.
        t0 = time.monotonic()
        seen = []
        while time.monotonic() - t0 < 0.9:
            seq += 1
            r = c.rw23(0, 31, 100, block(9, seq, trigger=seq))
            if not r[0] & 0x02:
                seen.append((bool(r[0] & 0x04), round((f64(r[19:23]) - 2.0) * 3600, 6)))
            time.sleep(0.01)
        runs = []
        for bit, off in seen:
            if not runs or runs[-1][0] != bit:
                runs.append((bit, set()))
            runs[-1][1].add(off)
        # The first 50 ms (bit 2 at 1, still 1 arcsec off) may fall between two latches on
        # a loaded machine; the 300 ms out of position and the settled rest may not.
        if runs and runs[0][0] and len(runs) == 3:
            check(runs[0][1] == {1.0}, "latched offsets in the first 50 ms %r" % runs)
            runs = runs[1:]
        check([b for b, _ in runs] == [False, True], "bit 2 runs %r" % runs)
        check(runs[0][1] == {1.0} and runs[1][1] == {0.0}, "latched offsets %r" % runs)
        c.close()
        return "%d latches after the profile: bit 2 1, 0, 1; 1 arcsec off until settled" % (
            len(seen))


def can_stream_options():
    # Restarted at every connect: a second connection streams again, unasked.
    with Peer(["--can-stream-hz", "200", "--can-stream-every-connect"]) as peer:
        for _ in range(2):
            c = CanClient(peer.info["can"])
            n = len(samples_a(c.frames(0.5)))
            check(70 <= n <= 130, "%d streamed samples in 0.5 s at 200 Hz" % n)
            c.send(0x601, [3])
            check((0x581, bytes([3, 0])) in c.frames(0.3), "stream stop unanswered")
            check(not samples_a(c.frames(0.3)), "streaming after the stop")
            c.close()
            time.sleep(0.1)
    # A stop that stops the stream unanswered; the status command is still answered.
    with Peer(["--can-stream-hz", "200", "--can-stop-unanswered"]) as peer:
        c = CanClient(peer.info["can"])
        c.frames(0.2)
        c.send(0x601, [3])
        got = c.frames(0.3)
        check(not any(i == 0x581 for i, _ in got), "the stop was answered")
        check(not samples_a(c.frames(0.3)), "streaming after the unanswered stop")
        c.send(0x601, [4])
        check((0x581, bytes([4, 0])) in c.frames(0.3), "status unanswered")
        c.close()
    return "a stream at every connect, stopped each time; a stop unanswered, status answered"


def log_time(peer, text):
    """The monotonic time (this process's clock) of the peer's first log line with text."""
    for ln in peer.log().splitlines():
        if text in ln:
            return peer.info["t0_monotonic"] + float(ln.split()[1].rstrip(":"))
    raise Failure("the peer's log lacks %r" % text)


def modbus_outage():
    # refuse: 1 s after the first request every connection closes and connects are refused
    # for 2 s; then the same port answers again.
    with Peer(["--modbus-outage", "1:2"]) as peer:
        port = peer.info["modbus_port"]
        c = ModbusClient(port)
        c.read(0, 1)
        time.sleep(1.2)
        try:
            c.read(0, 1)
            raise Failure("the connection survived the outage")
        except (Failure, OSError):
            pass
        c.close()
        end = time.monotonic() + 5.0
        while True:
            try:
                c = ModbusClient(port)
                c.read(0, 1)
                break
            except OSError:
                check(time.monotonic() < end, "the Modbus link did not come back in 5 s")
                time.sleep(0.02)
        back = time.monotonic()
        down, up = log_time(peer, "modbus: link down"), log_time(peer, "modbus: link back")
        check(1.9 <= up - down <= 2.0 + 0.2 * SCALE, "refused for %.2f s" % (up - down))
        check(0.0 <= back - up <= 0.1 * SCALE, "answered %.3f s after the link's return"
              % (back - up))
        c.close()
        refuse = up - down
    # silent: a request sent during the outage is answered (and acted on) once it is back.
    with Peer(["--modbus-outage", "0.5:2:silent"]) as peer:
        c = ModbusClient(peer.info["modbus_port"])
        c.read(0, 1)
        time.sleep(0.7)
        t0 = time.monotonic()
        c.write_block(100, block(9, 1, trigger=4242))
        late = time.monotonic() - t0
        up = log_time(peer, "modbus: link back")
        check(late >= 1.5 and time.monotonic() >= up, "answered after %.2f s" % late)
        regs = c.read(0, 31)
        check(regs[16] == 1 and (regs[17] << 16 | regs[18]) == 4242, "the late latch: %r"
              % regs[15:19])
        c.close()
    return "refused for %.2f s, answered at once after; a silent outage held a request %.2f s" \
        % (refuse, late)


def can_outage():
    with Peer(["--can-outage", "0.5:1.5", "--can-stream-hz", "100"]) as peer:
        c = CanClient(peer.info["can"])
        check(samples_a(c.frames(0.3)), "no stream before the outage")
        c.frames(1.0)
        check(c.eof, "the connection survived the outage")
        c.close()
        refused = 0
        end = time.monotonic() + 5.0
        while True:
            try:
                c = CanClient(peer.info["can"])
                break
            except OSError:
                check(time.monotonic() < end, "the CAN link did not come back in 5 s")
                refused += 1
                time.sleep(0.02)
        up = log_time(peer, "can: link back")
        check(time.monotonic() - up <= 0.1 * SCALE, "connected late after the return")
        check(refused > 10, "connects refused %d times only" % refused)
        # The DAQ ran on: the stream goes on after the reconnect (it was never stopped).
        check(samples_a(c.frames(0.3)), "no stream after the outage")
        c.close()
        down = log_time(peer, "can: link down")
        return "down %.2f s, %d connects refused, streaming on" % (up - down, refused)


# --------------------------------------------------------------------------------------------
# Serial DAQ client


def crc16(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


def serial_frame(ftype, payload):
    body = bytes([ftype, len(payload)]) + payload
    return b"\xA5\x5A" + body + struct.pack("<H", crc16(body))


class SerialClient:
    """Frames A5 5A type len payload crc16 (docs/protocols.md "Gyro DAQ on serial"), with a
    resynchronisation past garbage and cut frames, counted in skipped."""

    def __init__(self, path):
        self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
        tty.setraw(self.fd)
        self.buf = b""
        self.skipped = 0

    def close(self):
        os.close(self.fd)

    def send(self, ftype, payload=b""):
        os.write(self.fd, serial_frame(ftype, payload))

    def frames(self, duration):
        """[(type, payload)] of every good frame within duration seconds."""
        out = []
        end = time.monotonic() + duration
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return out
            r, _, _ = select.select([self.fd], [], [], left)
            if r:
                self.buf += os.read(self.fd, 65536)
            while True:
                i = self.buf.find(b"\xA5\x5A")
                if i < 0 or len(self.buf) < i + 6:
                    break
                ln = self.buf[i + 3]
                if len(self.buf) < i + 6 + ln:
                    break
                body = self.buf[i + 2:i + 4 + ln]
                if struct.unpack("<H", self.buf[i + 4 + ln:i + 6 + ln])[0] != crc16(body):
                    self.skipped += i + 2
                    self.buf = self.buf[i + 2:]
                    continue
                self.skipped += i
                self.buf = self.buf[i + 6 + ln:]
                out.append((body[0], body[2:]))


def serial_samples(frames):
    """(counter, seq, status, trigger, angle_nd) of every sample frame."""
    return [struct.unpack("<IHBHq", p) for t, p in frames if t == 0x01]


def serial_stream_unasked():
    hz = 1000
    with Peer(["--serial-stream-hz", str(hz)]) as peer:
        # Nobody reads for 1.5 s: the pty takes about 20 kB (0.9 s of 23-byte frames at
        # 1000 Hz), the rest overruns.
        time.sleep(1.5)
        c = SerialClient(peer.info["serial_gyro"])
        got = serial_samples(c.frames(1.0))
        check(got and all(x[2] == 0x02 and x[3] == 0 for x in got), "not all streamed")
        seqs = [x[1] for x in got]
        gaps = [(seqs[i + 1] - seqs[i]) % 65536 for i in range(len(seqs) - 1)]
        check(max(gaps) > 100, "no overrun gap after 1.5 s unread (largest step %d)"
              % max(gaps))
        check("serial_gyro: line full" in peer.log(), "the peer logged no overrun")
        # The stop (0x13) is acknowledged; nothing streamed follows the ack.
        c.send(0x13)
        fr = []
        end = time.monotonic() + 2.0
        while (0x20, bytes([0x13, 0])) not in fr:
            check(time.monotonic() < end, "stream stop unacknowledged")
            fr += c.frames(0.05)
        after = fr[fr.index((0x20, bytes([0x13, 0]))) + 1:] + c.frames(0.5)
        check(not serial_samples(after), "%d streamed samples after the stop's ack"
              % len(serial_samples(after)))
        # A trigger: its ack, then the latched sample under its id.
        c.send(0x11, struct.pack("<H", 21))
        fr = c.frames(0.3)
        check(fr[:1] == [(0x20, bytes([0x11, 0]))], "trigger answered %r" % fr[:1])
        lat = serial_samples(fr)
        check(len(lat) == 1 and lat[0][2] == 0x01 and lat[0][3] == 21, "latched %r" % lat)
        c.close()
        return "an overrun gap of %d samples after 1.5 s unread; stopped by 0x13" % (
            max(gaps) - 1)


CASES = {
    "serial_stream_unasked": serial_stream_unasked,
    "modbus_outage": modbus_outage,
    "can_outage": can_outage,
    "can_stream_options": can_stream_options,
    "modbus_fc23": modbus_fc23,
    "modbus_fc23_bounce": modbus_fc23_bounce,
    "in_position_bounce": in_position_bounce,
    "can_stream_unasked": can_stream_unasked,
    "modbus_latency": modbus_latency,
    "line_tgt": line_tgt,
    "line_hangup_twice": line_hangup_twice,
    "line_hangup_trg": line_hangup_trg,
    "line_hangup_trg_lost": line_hangup_trg_lost,
    "line_hangup_mvr_lost": line_hangup_mvr_lost,
    "line_hangup_mvr": line_hangup_mvr,
}


def main(argv):
    names = argv or list(CASES)
    failed = 0
    for name in names:
        t0 = time.monotonic()
        try:
            what = CASES[name]()
            print("ok   %-24s %5.1f s  %s" % (name, time.monotonic() - t0, what), flush=True)
        except Exception as e:  # a Failure, or a client's error: the case failed, say why
            failed += 1
            why = str(e) if isinstance(e, Failure) else "%s: %s" % (type(e).__name__, e)
            print("FAIL %-24s %5.1f s  %s" % (name, time.monotonic() - t0, why), flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
