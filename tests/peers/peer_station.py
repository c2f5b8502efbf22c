#!/usr/bin/python3
"""An independent device peer for gyrocal, written from the README's documented contract only
(its sections "Protocols" and "Trigger contract", now docs/protocols.md and docs/devices.md;
config/protocols/*.yaml).

One process hosts a minimal device per documented protocol, all sharing one physics model:

  * a turntable behind Modbus TCP on 127.0.0.1 (holding registers of
    config/protocols/turntable-modbus.yaml, function codes 3, 6 and 16, command 9 latch);
  * the same turntable behind the ASCII line protocol on a pseudo-terminal;
  * a gyro DAQ behind the framed serial protocol on a pseudo-terminal (CRC-16/CCITT-FALSE);
  * the same gyro DAQ as CAN frames (struct can_frame, 16 bytes a datagram) on an
    AF_UNIX SOCK_SEQPACKET socket path (the peer listens, a driver connects).

Where the documentation answers a protocol question (the status word, result codes, addresses and
functions, STA's pointing by name, acknowledgements) the peer follows it as of the merge of
main with the serial reconnect (415e8f8).

Physics: the table angle follows a trapezoidal profile (rate and acceleration limits); the gyro
senses the table's physical angle (plus an optional constant Earth-rate term) and its counter is
counter_start + round(K_true * angle_deg), wrapped to 16 or 32 bits. The DAQ's angle output is
counts / k_nominal since its last zero, in nano-degrees.

It prints one JSON line with its endpoints on standard output, then serves until SIGTERM or
SIGINT (exit 0). The pty endpoints ("line", "serial_gyro", listed in "stable_symlinks") are
symlinks to the current /dev/pts/N: a hang-up closes that pty and the link is re-pointed
atomically to a new one when the device comes back, so a driver reopens the same path. Stdlib
only.
"""

import argparse
import json
import math
import os
import select
import signal
import socket
import struct
import sys
import threading
import time
import tty

T0 = time.monotonic()


def now():
    return time.monotonic() - T0


def log(msg):
    sys.stderr.write("peer %8.3f: %s\n" % (now(), msg))
    sys.stderr.flush()


# --------------------------------------------------------------------------------------------
# Physics


class Table:
    """A single-axis table with a trapezoidal profile. Angles in degrees, physical (never
    zeroed); the reported position is physical - zero_offset."""

    # --in-position-bounce: a servo settling after its profile ended. For BOUNCE_IN_S the
    # table is within the in-position window (the flag set) but BOUNCE_DEG past the target,
    # then out of the window (the flag cleared) until BOUNCE_SETTLED_S, when it rests on the
    # target for good. The gyro senses the same angle.
    BOUNCE_IN_S = 0.050
    BOUNCE_SETTLED_S = 0.350
    BOUNCE_DEG = 1.0 / 3600  # 1 arcsec past the target, in the direction of the move

    def __init__(self, max_rate, accel, bounce=False):
        self.bounce = bounce
        self.lock = threading.RLock()
        self.max_rate = max_rate
        self.accel = accel
        self.zero_offset = 0.0
        self.pointing = 0
        self.fault_code = 0
        self.estop = False
        # current segment: start time, start position, start velocity, kind, params
        self.seg = ("rest", now(), 0.0)
        self.target = 0.0
        self.latch = None  # (trigger id, reported position, time) once latched
        self.arrived_ok = True  # the last move ran to its end (or a zero): in position
        self.forced_status_bits = 0  # fault injection

    # -- profile --------------------------------------------------------------------------
    def _profile(self, seg):
        """(distance, sign, ramp time, cruise time, peak rate, total time) of a move."""
        _, t0, p0, p1, v = seg
        d = abs(p1 - p0)
        s = 1.0 if p1 >= p0 else -1.0
        a = self.accel
        if d >= v * v / a:
            ta = v / a
            tc = (d - v * v / a) / v
            vp = v
        else:
            vp = math.sqrt(d * a)
            ta = vp / a
            tc = 0.0
        return d, s, ta, tc, vp, 2 * ta + tc

    def _settling(self, t):
        """With --in-position-bounce, seconds since the last move's profile ended while the
        table still settles (0 <= x < BOUNCE_SETTLED_S), else None."""
        if not self.bounce or self.seg[0] != "move":
            return None
        d, _, _, _, _, tt = self._profile(self.seg)
        x = t - self.seg[1] - tt
        return x if d > 0.0 and 0.0 <= x < self.BOUNCE_SETTLED_S else None

    def _state(self, t):
        """(physical angle, velocity, moving) at time t."""
        kind = self.seg[0]
        if kind == "rest":
            return self.seg[2], 0.0, False
        if kind == "move":
            _, t0, p0, p1, v = self.seg
            d, s, ta, tc, vp, tt = self._profile(self.seg)
            a = self.accel
            if d == 0.0:
                return p1, 0.0, False
            dt = t - t0
            if dt >= tt:
                if self._settling(t) is not None:
                    return p1 + s * self.BOUNCE_DEG, 0.0, False
                return p1, 0.0, False
            if dt < ta:
                x, vel = 0.5 * a * dt * dt, a * dt
            elif dt < ta + tc:
                x, vel = 0.5 * a * ta * ta + vp * (dt - ta), vp
            else:
                r = tt - dt
                x, vel = d - 0.5 * a * r * r, a * r
            return p0 + s * x, s * vel, True
        if kind == "spin":
            _, t0, p0, v = self.seg
            a = self.accel
            dt = t - t0
            ta = abs(v) / a
            s = 1.0 if v >= 0 else -1.0
            if dt < ta:
                return p0 + s * 0.5 * a * dt * dt, s * a * dt, True
            return p0 + s * (0.5 * a * ta * ta + abs(v) * (dt - ta)), v, v != 0.0
        raise AssertionError(kind)

    def physical(self, t=None):
        with self.lock:
            return self._state(now() if t is None else t)[0]

    def sample(self, t=None):
        """(reported position, rate, status, time)"""
        with self.lock:
            t = now() if t is None else t
            p, v, moving = self._state(t)
            return p - self.zero_offset, v, self.status(t), t

    def status(self, t=None):
        with self.lock:
            t = now() if t is None else t
            _, _, moving = self._state(t)
            st = 0x20  # remote
            if self.fault_code or self.estop:
                st |= 0x08
                st |= 0x10 if self.estop else 0
            elif not moving:
                st |= 0x01
            if moving:
                st |= 0x02
            elif self.arrived_ok:
                x = self._settling(t)
                if x is None or x < self.BOUNCE_IN_S:
                    st |= 0x04
            return st | self.forced_status_bits

    def faulted(self):
        return bool(self.fault_code or self.estop or self.forced_status_bits & 0x18)

    def _freeze(self, t):
        p, _, moving = self._state(t)
        if moving:
            self.arrived_ok = False  # cut short
        self.seg = ("rest", t, p)
        return p

    def _moving(self):
        return self._state(now())[2]

    # -- commands (each returns 0 ok or an error code of the protocol) ----------------------
    def move_to(self, target, rate):
        with self.lock:
            if not (math.isfinite(target) and math.isfinite(rate)) or not 0 < rate <= self.max_rate:
                return 5
            if self.faulted():
                return 2
            if self._moving():
                return 1
            t = now()
            p = self._freeze(t)
            self.target = target
            self.arrived_ok = True
            self.seg = ("move", t, p, target + self.zero_offset, rate)
            if self.bounce and p != self.seg[3]:
                tt = self._profile(self.seg)[5]
                log("table: move to %.6f deg: the profile ends at %.3f, in position until "
                    "%.3f, out until %.3f (1 arcsec past the target), then settled"
                    % (target, t + tt, t + tt + self.BOUNCE_IN_S, t + tt + self.BOUNCE_SETTLED_S))
            return 0

    def move_by(self, delta, rate):
        with self.lock:
            p, _, _ = self._state(now())
            base = self.target if self.arrived_ok else p - self.zero_offset
            return self.move_to(base + delta, rate)

    def spin(self, rate):
        with self.lock:
            if not math.isfinite(rate) or abs(rate) > self.max_rate:
                return 5
            if self.faulted():
                return 2
            t = now()
            p = self._freeze(t)
            self.arrived_ok = False
            self.seg = ("spin", t, p, rate)
            return 0

    def stop(self):
        with self.lock:
            self._freeze(now())
            return 0

    def emergency_stop(self):
        with self.lock:
            self._freeze(now())
            self.estop = True
            self.fault_code = 2
            return 0

    def clear(self):
        with self.lock:
            self.estop = False
            self.fault_code = 0
            return 0

    def zero(self):
        with self.lock:
            if self.faulted():
                return 2
            if self._moving():
                return 1
            p = self._freeze(now())
            self.zero_offset = p
            self.target = 0.0
            self.arrived_ok = True
            return 0

    def set_pointing(self, code):
        with self.lock:
            if not 0 <= code <= 4:
                return 5
            self.pointing = code
            return 0

    def do_latch(self, trig_id):
        with self.lock:
            pos, _, _, t = self.sample()
            self.latch = (trig_id, pos, t)
            return 0


class Gyro:
    """The DAQ: a free-running pulse counter on the table's physical angle."""

    def __init__(self, table, args):
        self.table = table
        self.lock = threading.RLock()
        self.k_true = args.k_true
        self.k_nominal = args.k_nominal
        self.bits = args.counter_bits
        self.counter_start = args.counter_start
        self.earth_deg_s = args.earth_rate_deg_h / 3600.0
        self.zero_counts = self.raw_counts(now())
        self.seq = 0
        self.latched = 0  # latched samples made so far (trigger count)
        self.args = args

    def raw_counts(self, t):
        ang = self.table.physical(t) + self.earth_deg_s * t
        return self.counter_start + int(round(self.k_true * ang))

    def zero(self):
        with self.lock:
            self.zero_counts = self.raw_counts(now())

    def make_sample(self, trig_id, latched):
        """A dict describing one sample; the next sequence number is taken."""
        with self.lock:
            t = now()
            raw = self.raw_counts(t)
            self.seq += 1
            status = 0x01 if latched else 0x02
            n = None
            if latched:
                self.latched += 1
                n = self.latched
                if self.args.gyro_fault_from and n >= self.args.gyro_fault_from:
                    status |= 0x80
            angle_nd = int(round((raw - self.zero_counts) / self.k_nominal * 1e9))
            return {
                "counter": raw % (1 << self.bits),
                "seq": self.seq,
                "status": status,
                "trigger": trig_id & 0xFFFF,
                "angle_nd": angle_nd,
                "n": n,
                "t": t,
            }


# --------------------------------------------------------------------------------------------
# Modbus TCP turntable


def f64_words(x):
    return list(struct.unpack(">4H", struct.pack(">d", x)))


def f32_words(x):
    return list(struct.unpack(">2H", struct.pack(">f", x)))


def u32_words(x):
    return [(x >> 16) & 0xFFFF, x & 0xFFFF]


def i32_words(x):
    return u32_words(x & 0xFFFFFFFF)


class ModbusTable:
    NREG = 113
    RW = range(100, 113)

    def __init__(self, table, args):
        self.table = table
        self.args = args
        self.lock = threading.Lock()
        self.gateway = threading.Lock()  # --modbus-latency-ms: one request at a time
        self.cmd = [0] * 13  # registers 100..112
        self.last_seq = 0
        self.result = 0
        self.ack = 0
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", args.modbus_port))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.reads = 0
        self.requests = {}  # function code -> requests received
        self.latches = 0
        self.latch_faulted = False
        threading.Thread(target=self.accept_loop, daemon=True).start()

    def registers(self):
        tb = self.table
        pos, rate, st, t = tb.sample()
        lid, lpos, lt = tb.latch or (0, 0.0, 0.0)
        r = [0] * self.NREG
        if self.latch_faulted:
            st = (st & ~0x01) | 0x18
        r[0] = st
        r[1] = tb.fault_code
        r[2:6] = f64_words(pos)
        r[6:10] = f64_words(rate)
        r[10:14] = f64_words(tb.target)
        r[14] = tb.pointing
        r[15] = self.result & 0xFFFF
        r[16] = self.ack
        r[17:19] = u32_words(lid)
        r[19:23] = f64_words(lpos)
        r[23:27] = f64_words(lt)
        r[27:31] = f64_words(t)
        r[31:33] = f32_words(tb.max_rate)
        r[33:35] = f32_words(tb.accel)
        r[35:37] = i32_words(int(round(pos * 1000)))
        r[100:113] = self.cmd
        return r

    def execute(self):
        c = self.cmd
        seq = c[10]
        if seq == self.ack:
            return
        target = struct.unpack(">d", struct.pack(">4H", *c[0:4]))[0]
        rate = struct.unpack(">d", struct.pack(">4H", *c[4:8]))[0]
        pointing = c[8]
        code = c[9]
        trig = (c[11] << 16) | c[12]
        tb = self.table
        if self.latch_faulted and code in (1, 2, 3):
            log("modbus: command %d received after a status with the fault bits" % code)
        if self.args.trace:
            log("modbus cmd %d seq %d target %g rate %g trigger %d"
                % (code, seq, target, rate, trig))
        if code == 1:
            res = tb.move_to(target, rate)
        elif code == 2:
            res = tb.move_by(target, rate)
        elif code == 3:
            res = tb.spin(rate)
        elif code == 4:
            res = tb.stop()
        elif code == 5:
            res = tb.emergency_stop()
        elif code == 6:
            res = tb.clear()
        elif code == 7:
            res = tb.zero()
        elif code == 8:
            res = tb.set_pointing(pointing)
        elif code == 9:
            res = tb.do_latch(trig)
            self.latches += 1
            n = self.args.modbus_latch_fault
            if n and self.latches >= n and not self.latch_faulted:
                self.latch_faulted = True
                log("modbus: status carries 0x18 from latch command #%d (trigger %d) on"
                    % (self.latches, trig))
        else:
            res = 4
        self.result = res
        self.ack = seq

    def accept_loop(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            threading.Thread(target=self.serve, args=(conn,), daemon=True).start()

    @staticmethod
    def recv_exact(conn, n):
        buf = b""
        while len(buf) < n:
            chunk = conn.recv(n - len(buf))
            if not chunk:
                raise EOFError
            buf += chunk
        return buf

    def serve(self, conn):
        try:
            while True:
                hdr = self.recv_exact(conn, 7)
                tid, proto, length, unit = struct.unpack(">HHHB", hdr)
                pdu = self.recv_exact(conn, length - 1)
                lat_s = self.args.modbus_latency_ms / 1000.0
                if lat_s > 0:
                    # --modbus-latency-ms: a serial controller behind a TCP gateway. The
                    # gateway serves one request at a time (whatever the connection); the
                    # controller acts on it halfway through the round trip (the request's
                    # way down the serial line), the reply arrives after the whole of it.
                    with self.gateway:
                        time.sleep(lat_s / 2)
                        reply = self.handle(pdu)
                        time.sleep(lat_s / 2)
                        conn.sendall(struct.pack(">HHHB", tid, proto, len(reply) + 1, unit)
                                     + reply)
                    continue
                reply = self.handle(pdu)
                conn.sendall(struct.pack(">HHHB", tid, proto, len(reply) + 1, unit) + reply)
        except (EOFError, OSError):
            pass
        finally:
            conn.close()

    def handle(self, pdu):
        fc = pdu[0]
        self.requests[fc] = self.requests.get(fc, 0) + 1

        def exc(code):
            return bytes([fc | 0x80, code])

        with self.lock, self.table.lock:
            if fc == 3:
                if len(pdu) != 5:
                    return exc(3)
                addr, count = struct.unpack(">HH", pdu[1:5])
                if not 1 <= count <= 125:
                    return exc(3)
                if addr + count > self.NREG:
                    return exc(2)
                self.reads += 1
                regs = self.registers()[addr:addr + count]
                if self.args.trace:
                    log("modbus read %d..%d" % (addr, addr + count - 1))
                return bytes([fc, 2 * count]) + struct.pack(">%dH" % count, *regs)
            if fc == 6:
                if len(pdu) != 5:
                    return exc(3)
                addr, value = struct.unpack(">HH", pdu[1:5])
                if addr not in self.RW:
                    return exc(2)
                self.cmd[addr - 100] = value
                if addr == 110:
                    self.execute()
                return pdu
            if fc == 23 and not self.args.modbus_no_fc23:
                # docs/protocols.md "One round trip": read/write multiple registers. The
                # write acts exactly as a function 16 of the same registers, then the read
                # shows the state after it (command_ack, command_result, the latch, status and
                # position of one instant). Quantities and byte count are checked first (03),
                # then both ranges (02); a refused request writes nothing and reads nothing.
                if len(pdu) < 10:
                    return exc(3)
                raddr, rcount, waddr, wcount, nbytes = struct.unpack(">HHHHB", pdu[1:10])
                if (not 1 <= rcount <= 125 or not 1 <= wcount <= 121 or nbytes != 2 * wcount
                        or len(pdu) != 10 + nbytes):
                    return exc(3)
                if raddr + rcount > self.NREG or waddr < 100 or waddr + wcount > 113:
                    return exc(2)
                vals = struct.unpack(">%dH" % wcount, pdu[10:10 + nbytes])
                for i, v in enumerate(vals):
                    self.cmd[waddr - 100 + i] = v
                if waddr <= 110 < waddr + wcount:
                    self.execute()
                regs = self.registers()[raddr:raddr + rcount]
                if self.args.trace:
                    log("modbus 23: wrote %d..%d, read %d..%d"
                        % (waddr, waddr + wcount - 1, raddr, raddr + rcount - 1))
                return bytes([fc, 2 * rcount]) + struct.pack(">%dH" % rcount, *regs)
            if fc == 16:
                if len(pdu) < 6:
                    return exc(3)
                addr, count, nbytes = struct.unpack(">HHB", pdu[1:6])
                if nbytes != 2 * count or len(pdu) != 6 + nbytes or not 1 <= count <= 123:
                    return exc(3)
                if addr < 100 or addr + count > 113:
                    return exc(2)
                vals = struct.unpack(">%dH" % count, pdu[6:6 + nbytes])
                for i, v in enumerate(vals):
                    self.cmd[addr - 100 + i] = v
                if addr <= 110 < addr + count:
                    self.execute()
                return bytes([fc]) + struct.pack(">HH", addr, count)
            return exc(1)


# --------------------------------------------------------------------------------------------
# Pseudo-terminals with a stable symlink and scheduled hang-ups


class PtyLink:
    """A pty whose slave is exposed at a symlink: the link's stable path, which a driver opens
    again after a hang-up (the pty's own /dev/pts/N changes). hangup=(T, D): T seconds after the
    first byte received, close the pty; D seconds later open a new one and re-point the symlink
    to it atomically. hangup_after_handler(D) does the same at once, from the reader thread (the
    handler of a request asks for it: --line-hangup-on)."""

    def __init__(self, name, link_path, hangup=None):
        self.name = name
        self.link = link_path
        self.hangup = hangup
        self.master = None
        self.slave = None
        self.first_rx = None
        self.hung_up = False
        self.pending_hangup = None  # seconds away, set by a handler on the reader thread
        self.hangups = 0
        self.wlock = threading.Lock()
        self.open_new()

    def hangup_after_handler(self, down_s):
        """Called by on_bytes (the reader thread): once it returns, the pty is closed (the
        driver's slave sees end of file and HUP) and comes back after down_s at the same
        symlink; bytes received after the request that asked for it are lost with the line."""
        self.pending_hangup = down_s

    def _hang_up(self, down_s, on_bytes):
        self.hangups += 1
        log("%s: hang-up (closing the pty for %.1f s)" % (self.name, down_s))
        self.close()
        time.sleep(down_s)
        self.open_new()
        log("%s: back" % self.name)
        on_bytes(None)  # reset the parser

    def open_new(self):
        master, slave = os.openpty()
        tty.setraw(slave)
        tty.setraw(master)
        os.set_blocking(master, False)
        path = os.ttyname(slave)
        tmp = self.link + ".tmp"
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        os.symlink(path, tmp)
        os.rename(tmp, self.link)
        self.master, self.slave = master, slave
        log("%s: %s -> %s" % (self.name, self.link, path))

    def close(self):
        with self.wlock:
            for fd in (self.master, self.slave):
                if fd is not None:
                    try:
                        os.close(fd)
                    except OSError:
                        pass
            self.master = self.slave = None

    def write(self, data):
        with self.wlock:
            if self.master is None:
                return
            end = time.monotonic() + 1.0
            while data and time.monotonic() < end:
                try:
                    n = os.write(self.master, data)
                    data = data[n:]
                except BlockingIOError:
                    time.sleep(0.001)
                except OSError:
                    return

    def run(self, on_bytes):
        """Read forever, calling on_bytes(data); handles the scheduled hang-up."""
        while True:
            if self.hangup and self.first_rx is not None and not self.hung_up:
                T, D = self.hangup
                if now() - self.first_rx >= T:
                    self.hung_up = True
                    self._hang_up(D, on_bytes)
                    continue
            fd = self.master
            try:
                r, _, _ = select.select([fd], [], [], 0.05)
            except (OSError, ValueError):
                time.sleep(0.05)
                continue
            if not r:
                continue
            try:
                data = os.read(fd, 4096)
            except BlockingIOError:
                continue
            except OSError:
                # EIO: no one has the slave open (we keep ours, so rarely); keep waiting
                time.sleep(0.01)
                continue
            if data:
                if self.first_rx is None:
                    self.first_rx = now()
                on_bytes(data)
                if self.pending_hangup is not None:
                    down_s, self.pending_hangup = self.pending_hangup, None
                    self._hang_up(down_s, on_bytes)


# --------------------------------------------------------------------------------------------
# Line-protocol turntable


def line_checksum(payload):
    x = 0
    for b in payload.encode("ascii"):
        x ^= b
    return "%02X" % x


POINTINGS = ["up", "north", "south", "east", "west"]


class LineTable:
    def __init__(self, table, args, link_path):
        self.table = table
        self.args = args
        self.pos_queries = 0
        self.pos_faulted = False
        self.buf = b""
        # --line-hangup-on CMD[:N]: the Nth request CMD (the first by default) is executed and
        # then the line hangs up before the reply goes out, as a USB adapter pulled just then.
        self.hangup_on = parse_hangup_on(args.line_hangup_on)
        self.hangup_seen = 0
        self.pty = PtyLink("line", link_path, parse_hangup(args.line_hangup))
        threading.Thread(target=self.pty.run, args=(self.on_bytes,), daemon=True).start()

    def on_bytes(self, data):
        if data is None:
            self.buf = b""
            return
        self.buf += data
        while b"\n" in self.buf:
            line, self.buf = self.buf.split(b"\n", 1)
            line = line.strip(b"\r")
            if not line:
                continue
            try:
                text = line.decode("ascii")
            except UnicodeDecodeError:
                continue
            if "*" not in text:
                continue  # garbage: no checksum
            payload, cs = text.rsplit("*", 1)
            if cs.upper() != line_checksum(payload):
                continue  # bad checksum: discarded
            hang_up = False
            if self.hangup_on and payload.split()[:1] == [self.hangup_on[0]]:
                self.hangup_seen += 1
                hang_up = self.hangup_seen == self.hangup_on[1]
            if hang_up and self.args.line_hangup_lost:
                log("line: %r lost with the line (not executed); hanging up" % payload)
                self.buf = b""
                self.pty.hangup_after_handler(self.args.line_hangup_down_s)
                return
            reply = self.handle(payload)
            if self.args.trace:
                log("line rx %r -> %r" % (payload, reply))
            if hang_up:
                log("line: %r executed (its reply would be %r); hanging up before the "
                    "reply" % (payload, reply))
                self.buf = b""
                self.pty.hangup_after_handler(self.args.line_hangup_down_s)
                return
            if reply is not None:
                self.pty.write(("%s*%s\r\n" % (reply, line_checksum(reply))).encode("ascii"))

    def handle(self, payload):
        tb = self.table
        parts = payload.split()
        if not parts:
            return "ERR 5 empty request"
        cmd, a = parts[0].upper(), parts[1:]

        def num(i):
            return float(a[i])

        nargs = {"IDN?": 0, "POS?": 0, "STA?": 0, "LAT?": 0, "TGT?": 0, "STP": 0, "EST": 0,
                 "CLR": 0, "ZER": 0, "MOV": 2, "MVR": 2, "SPN": 1, "PNT": 1, "TRG": 1}
        if self.args.line_no_tgt:
            del nargs["TGT?"]  # an older controller: ERR 4, as for any unknown request
        if cmd not in nargs:
            return "ERR 4 unknown command"
        if len(a) != nargs[cmd]:
            return "ERR 5 bad request"

        def ok(res, name):
            if res == 0:
                return "OK " + name
            texts = {1: "invalid state", 2: "fault", 3: "not supported", 4: "unknown command",
                     5: "bad request"}
            return "ERR %d %s" % (res, texts[res])

        try:
            with tb.lock:
                if cmd == "IDN?":
                    return "IDN gyrocal-sim turntable"
                if cmd == "POS?":
                    self.pos_queries += 1
                    pos, rate, st, t = tb.sample()
                    n = self.args.table_fault_pos
                    if n and self.pos_queries >= n:
                        if not self.pos_faulted:
                            log("line: POS? #%d and later carry status bits 0x18 (scope %s)"
                                % (self.pos_queries, self.args.table_fault_scope))
                            self.pos_faulted = True
                            if self.args.table_fault_scope == "all":
                                tb.forced_status_bits = 0x18
                                tb.fault_code = 1
                        st = (st & ~0x01) | 0x18
                    return "POS %.9f %.9f %04X %.6f" % (pos, rate, st, t)
                if self.pos_faulted and cmd not in ("STA?", "LAT?", "TRG", "IDN?"):
                    log("line: %r received after a POS? reply with the fault bits" % payload)
                if cmd == "STA?":
                    return "STA %04X %d %s" % (tb.status(), tb.fault_code,
                                               POINTINGS[tb.pointing])
                if cmd == "MOV":
                    return ok(tb.move_to(num(0), num(1)), "MOV")
                if cmd == "MVR":
                    return ok(tb.move_by(num(0), num(1)), "MVR")
                if cmd == "SPN":
                    return ok(tb.spin(num(0)), "SPN")
                if cmd == "STP":
                    return ok(tb.stop(), "STP")
                if cmd == "EST":
                    return ok(tb.emergency_stop(), "EST")
                if cmd == "CLR":
                    return ok(tb.clear(), "CLR")
                if cmd == "ZER":
                    return ok(tb.zero(), "ZER")
                if cmd == "PNT":
                    if len(a) != 1 or a[0].lower() not in POINTINGS:
                        return "ERR 5 bad request"
                    return ok(tb.set_pointing(POINTINGS.index(a[0].lower())), "PNT")
                if cmd == "TRG":
                    tid = int(a[0])
                    tb.do_latch(tid)
                    return "OK TRG %d" % tid
                if cmd == "TGT?":
                    # target_deg, the target of the last accepted move: 0 after a zero and
                    # at power-on (docs/protocols.md, the line protocol's table).
                    return "TGT %.9f" % tb.target
                if cmd == "LAT?":
                    if tb.latch is None:
                        return "ERR 1 no latch yet"
                    lid, lpos, lt = tb.latch
                    return "LAT %d %.9f %.6f" % (lid, lpos, lt)
                return "ERR 4 unknown command"
        except (IndexError, ValueError):
            return "ERR 5 bad request"


# --------------------------------------------------------------------------------------------
# Streaming (shared by both gyro links)


class Streamer:
    """Streamed samples at a rate, on a thread of its own. A sample is emitted under the
    condition's lock, so once stop() returns no streamed sample follows: a DAQ answers a
    stream stop after its last streamed frame."""

    def __init__(self, gyro, emit):
        self.gyro = gyro
        self.emit = emit
        self.rate = 0
        self.cv = threading.Condition()
        threading.Thread(target=self.loop, daemon=True).start()

    def start(self, rate_hz):
        with self.cv:
            self.rate = rate_hz
            self.cv.notify()

    def stop(self):
        with self.cv:
            self.rate = 0
            self.cv.notify()

    def loop(self):
        nxt = None
        while True:
            with self.cv:
                while self.rate <= 0:
                    nxt = None
                    self.cv.wait()
                period = 1.0 / self.rate
                t = time.monotonic()
                if nxt is None:
                    nxt = t
                if t < nxt:
                    self.cv.wait(min(nxt - t, 0.05))
                    continue
                nxt += period
                if nxt < t - 1.0:
                    nxt = t
                self.emit(self.gyro.make_sample(0, latched=False))


# --------------------------------------------------------------------------------------------
# Serial gyro DAQ


def crc16_ccitt_false(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
            crc &= 0xFFFF
    return crc


assert crc16_ccitt_false(b"123456789") == 0x29B1


def frame(ftype, payload):
    body = bytes([ftype, len(payload)]) + payload
    return b"\xA5\x5A" + body + struct.pack("<H", crc16_ccitt_false(body))


class SerialGyro:
    def __init__(self, gyro, args, link_path):
        self.gyro = gyro
        self.args = args
        self.buf = b""
        self.latched_frames = 0
        self.pty = PtyLink("serial_gyro", link_path, parse_hangup(args.serial_gyro_hangup))
        self.streamer = Streamer(gyro, self.send_sample)
        threading.Thread(target=self.pty.run, args=(self.on_bytes,), daemon=True).start()

    def send_sample(self, s):
        payload = struct.pack("<IHBHq", s["counter"], s["seq"] & 0xFFFF, s["status"],
                              s["trigger"], s["angle_nd"])
        fr = frame(0x01, payload)
        if s["n"] is not None:
            n = s["n"]
            if self.args.drop_latched == n:
                log("serial_gyro: dropping latched sample #%d (trigger %d, seq %d)"
                    % (n, s["trigger"], s["seq"]))
                return
            if self.args.bad_crc == n:
                log("serial_gyro: corrupting the CRC of latched sample #%d (trigger %d)"
                    % (n, s["trigger"]))
                fr = fr[:-2] + bytes([fr[-2] ^ 0xFF, fr[-1]])
        self.pty.write(fr)

    def ack(self, ftype, result=0):
        self.pty.write(frame(0x20, bytes([ftype, result])))

    def on_bytes(self, data):
        if data is None:
            self.buf = b""
            self.streamer.stop()
            return
        self.buf += data
        while True:
            i = self.buf.find(b"\xA5\x5A")
            if i < 0:
                self.buf = self.buf[-1:] if self.buf.endswith(b"\xA5") else b""
                return
            self.buf = self.buf[i:]
            if len(self.buf) < 4:
                return
            ftype, ln = self.buf[2], self.buf[3]
            if len(self.buf) < 6 + ln:
                return
            body = self.buf[2:4 + ln]
            crc = struct.unpack("<H", self.buf[4 + ln:6 + ln])[0]
            if crc != crc16_ccitt_false(body):
                self.buf = self.buf[2:]
                continue
            self.buf = self.buf[6 + ln:]
            self.handle(ftype, body[2:])

    def handle(self, ftype, payload):
        if ftype == 0x10:
            self.gyro.zero()
            self.ack(ftype)
        elif ftype == 0x11:
            if len(payload) != 2:
                self.ack(ftype, 2)
                return
            (tid,) = struct.unpack("<H", payload[:2])
            if not self.args.no_trigger_ack:
                self.ack(ftype)
            self.send_sample(self.gyro.make_sample(tid, latched=True))
        elif ftype == 0x12:
            if len(payload) != 2 or payload == b"\0\0":
                self.ack(ftype, 2)
                return
            (rate,) = struct.unpack("<H", payload[:2])
            self.ack(ftype)
            log("serial_gyro: stream start %d Hz" % rate)
            self.streamer.start(rate)
        elif ftype == 0x13:
            self.streamer.stop()
            self.ack(ftype)
            log("serial_gyro: stream stop")
        else:
            self.ack(ftype, 1)


# --------------------------------------------------------------------------------------------
# CAN gyro DAQ on an AF_UNIX SOCK_SEQPACKET socket path


def outq(sock):
    """Bytes sent on sock that its peer has not read yet (SIOCOUTQ)."""
    import fcntl
    try:
        return struct.unpack("i", fcntl.ioctl(sock.fileno(), 0x5411, b"\0" * 4))[0]
    except OSError:
        return -1


def can_frame(can_id, data):
    return struct.pack("<IB3x", can_id, len(data)) + bytes(data).ljust(8, b"\0")


class CanGyro:
    SYNC, CMD, REPLY, A, B, HB = 0x080, 0x601, 0x581, 0x181, 0x281, 0x701

    def __init__(self, gyro, args, path):
        self.gyro = gyro
        self.args = args
        self.path = path
        self.clients = []
        self.overflows = 0
        self.sent = 0
        # --can-stream-hz: the DAQ streams from its power-on until a stream stop, as many do;
        # the stream starts when the first driver connects (before, the bus has no receiver).
        self.unasked_hz = args.can_stream_hz
        self.clock = threading.Lock()
        try:
            os.unlink(path)
        except FileNotFoundError:
            pass
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.sock.bind(path)
        self.sock.listen(8)
        self.streamer = Streamer(gyro, self.send_sample)
        threading.Thread(target=self.accept_loop, daemon=True).start()
        threading.Thread(target=self.heartbeat, daemon=True).start()

    def broadcast(self, fr):
        # A CAN controller never waits for a receiver: a frame that finds the receiver's
        # queue full is lost there (as a SocketCAN socket's receive-buffer overflow), and the
        # DAQ streams on at its rate. --can-blocking sends as a blocking socket would.
        with self.clock:
            for c in list(self.clients):
                try:
                    if self.args.can_blocking:
                        c.send(fr)
                    else:
                        c.send(fr, socket.MSG_DONTWAIT)
                    self.sent += 1
                except BlockingIOError:
                    self.overflows += 1
                    if self.overflows in (1, 10, 100, 1000) or self.overflows % 10000 == 0:
                        log("can: receiver queue full, %d frames lost so far" % self.overflows)
                except OSError:
                    self.clients.remove(c)

    def heartbeat(self):
        while True:
            if self.args.trace:
                for _ in range(4):
                    time.sleep(0.25)
                    with self.clock:
                        q = [outq(c) for c in self.clients]
                    log("can: bytes unread by the clients %r, frames lost %d"
                        % (q, self.overflows))
            else:
                time.sleep(1.0)
            st = 0x80 if (self.args.gyro_fault_from
                          and self.gyro.latched >= self.args.gyro_fault_from) else 0
            self.broadcast(can_frame(self.HB, [st]))

    def send_sample(self, s):
        if self.args.trace:
            log("can sample %r" % s)
        seq = s["seq"] & 0xFF
        a = can_frame(self.A, struct.pack("<IBBH", s["counter"] & 0xFFFFFFFF, seq, s["status"],
                                          s["trigger"]))
        seq_b = seq
        if s["n"] is not None:
            n = s["n"]
            if self.args.drop_latched == n:
                log("can: dropping latched sample #%d (trigger %d, seq %d)"
                    % (n, s["trigger"], seq))
                return
            if self.args.can_seq_mismatch == n:
                seq_b = (seq + 1) & 0xFF
                log("can: latched sample #%d (trigger %d): A seq %d, B seq %d"
                    % (n, s["trigger"], seq, seq_b))
        ang = s["angle_nd"] & ((1 << 56) - 1)
        b = can_frame(self.B, ang.to_bytes(7, "little") + bytes([seq_b]))
        self.broadcast(a)
        self.broadcast(b)

    def accept_loop(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            if self.args.can_sndbuf:
                conn.setsockopt(socket.SOL_SOCKET, 32, self.args.can_sndbuf)  # SO_SNDBUFFORCE
            with self.clock:
                self.clients.append(conn)
            log("can: client connected (send buffer %d bytes)"
                % conn.getsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF))
            if self.unasked_hz:
                log("can: streaming %d Hz unasked, as after power-on, until a stream stop"
                    % self.unasked_hz)
                self.streamer.start(self.unasked_hz)
                # The DAQ's state outlives the host's socket: a reconnect finds it as it was
                # left, unless it is powered through the host's adapter and so restarts with
                # every connect (--can-stream-every-connect).
                if not self.args.can_stream_every_connect:
                    self.unasked_hz = 0
            threading.Thread(target=self.serve, args=(conn,), daemon=True).start()

    def serve(self, conn):
        try:
            while True:
                fr = conn.recv(64)
                if not fr:
                    break
                if len(fr) < 16:
                    continue
                can_id, dlc = struct.unpack("<IB", fr[:5])
                if self.args.trace:
                    log("can rx %s (bytes unread by the client: %d)" % (fr.hex(), outq(conn)))
                data = fr[8:8 + min(dlc, 8)]
                self.handle(can_id & 0x1FFFFFFF, data)
        except OSError:
            pass
        finally:
            with self.clock:
                if conn in self.clients:
                    self.clients.remove(conn)
            conn.close()
            log("can: client gone")

    def handle(self, can_id, data):
        if can_id == self.SYNC:
            if len(data) < 2:
                return
            (tid,) = struct.unpack("<H", data[:2])
            self.send_sample(self.gyro.make_sample(tid, latched=True))
        elif can_id == self.CMD:
            if not data:
                return
            c = data[0]
            want = {1: 1, 2: 3, 3: 1, 4: 1}
            if c not in want:
                self.broadcast(can_frame(self.REPLY, [c, 1]))
                return
            if len(data) != want[c] or (c == 2 and data[1:3] == b"\0\0"):
                self.broadcast(can_frame(self.REPLY, [c, 2]))
                return
            if c == 1:
                self.gyro.zero()
                self.broadcast(can_frame(self.REPLY, [1, 0]))
            elif c == 2:
                rate = struct.unpack("<H", data[1:3])[0]
                log("can: stream start %d Hz" % rate)
                self.streamer.start(rate)
                self.broadcast(can_frame(self.REPLY, [2, 0]))
            elif c == 3:
                # docs/protocols.md "Stream stop at connect": answered whether or not the
                # DAQ streams, after its last streamed frame (Streamer.stop returns then).
                self.streamer.stop()
                if self.args.can_stop_unanswered:
                    log("can: stream stop (stopped, not answered)")
                    return
                log("can: stream stop")
                self.broadcast(can_frame(self.REPLY, [3, 0]))
            elif c == 4:  # answered 0: the status bits come on the heartbeat
                self.broadcast(can_frame(self.REPLY, [4, 0]))


# --------------------------------------------------------------------------------------------


def parse_hangup(text):
    if not text:
        return None
    t, d = text.split(":")
    return float(t), float(d)


def parse_hangup_on(text):
    """CMD or CMD:N (N >= 1) -> (CMD, N); None without the option."""
    if not text:
        return None
    cmd, _, n = text.partition(":")
    return cmd.upper(), int(n) if n else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dir", required=True, help="folder for the pty symlinks and CAN socket")
    ap.add_argument("--modbus-port", type=int, default=0, help="0: ephemeral")
    ap.add_argument("--max-rate", type=float, default=300.0, help="deg/s")
    ap.add_argument("--accel", type=float, default=120.0, help="deg/s^2")
    ap.add_argument("--k-true", type=float, default=2768.5, help="true counts/deg")
    ap.add_argument("--k-nominal", type=float, default=2768.0,
                    help="the DAQ's configured counts/deg (its angle output)")
    ap.add_argument("--counter-bits", type=int, choices=(16, 32), default=32)
    ap.add_argument("--counter-start", type=int, default=0)
    ap.add_argument("--earth-rate-deg-h", type=float, default=0.0,
                    help="constant rate added to the sensed angle")
    ap.add_argument("--drop-latched", type=int, default=0, metavar="N",
                    help="drop the Nth latched sample (1-based, either gyro link)")
    ap.add_argument("--bad-crc", type=int, default=0, metavar="N",
                    help="corrupt the CRC of the Nth latched serial sample frame")
    ap.add_argument("--can-seq-mismatch", type=int, default=0, metavar="N",
                    help="give CAN frames A and B different sequence numbers at trigger N")
    ap.add_argument("--gyro-fault-from", type=int, default=0, metavar="N",
                    help="set the gyro fault bit 0x80 from latched sample N on")
    ap.add_argument("--table-fault-pos", type=int, default=0, metavar="N",
                    help="line table: status carries fault and e-stop (0x18) from POS? #N on")
    ap.add_argument("--table-fault-scope", choices=("pos", "all"), default="pos",
                    help="pos: only the POS? replies carry the bits (the table moves on); "
                         "all: the table is faulted (fault code 1) from then on")
    ap.add_argument("--modbus-latch-fault", type=int, default=0, metavar="N",
                    help="Modbus table: status (register 0) carries 0x18 from the Nth latch "
                         "command (9) on")
    ap.add_argument("--modbus-latency-ms", type=float, default=0.0, metavar="N",
                    help="Modbus TCP: answer every request N ms after it arrives, one at a "
                         "time over all connections (a serial table behind a gateway); the "
                         "table acts on it after N/2 ms")
    ap.add_argument("--in-position-bounce", action="store_true",
                    help="after every move the in-position flag is set for 50 ms, cleared, "
                         "and set for good 300 ms later; the angle is 1 arcsec past the "
                         "target until then (moving stays 0: the profile has ended)")
    ap.add_argument("--modbus-no-fc23", action="store_true",
                    help="Modbus: a controller without function 23 (answers exception 01)")
    ap.add_argument("--line-hangup", metavar="T:D",
                    help="close the line pty T s after its first byte, reopen after D s")
    ap.add_argument("--line-hangup-on", metavar="CMD[:N]",
                    help="line table: execute the Nth request CMD (1st by default; TRG, MVR, "
                         "...), then hang up before its reply; back at the same symlink after "
                         "--line-hangup-down-s")
    ap.add_argument("--line-hangup-lost", action="store_true",
                    help="with --line-hangup-on: the request is lost with the line (not "
                         "executed) instead of executed and unanswered")
    ap.add_argument("--line-no-tgt", action="store_true",
                    help="line table: an older controller without TGT? (answers ERR 4)")
    ap.add_argument("--line-hangup-down-s", type=float, default=1.0, metavar="S",
                    help="how long the --line-hangup-on hang-up lasts (1 s)")
    ap.add_argument("--serial-gyro-hangup", metavar="T:D",
                    help="close the serial gyro pty T s after its first byte, reopen after D s")
    ap.add_argument("--can-stream-hz", type=int, default=0, metavar="N",
                    help="CAN: stream samples unasked at N Hz from the first connection on "
                         "(as a DAQ does after power-on) until a stream stop (command 3); "
                         "frames that find the receiver's queue full are lost")
    ap.add_argument("--can-stream-every-connect", action="store_true",
                    help="with --can-stream-hz: the DAQ restarts its stream at every connect "
                         "(powered through the host's adapter), not only at the first")
    ap.add_argument("--can-stop-unanswered", action="store_true",
                    help="CAN: a stream stop (command 3) stops the stream but is not answered "
                         "(an older DAQ firmware); status (4) is still answered")
    ap.add_argument("--can-blocking", action="store_true",
                    help="CAN: block on a full receiver queue instead of losing the frame")
    ap.add_argument("--can-sndbuf", type=int, default=0, metavar="BYTES",
                    help="CAN: the send buffer of a client's socket (default: the system's)")
    ap.add_argument("--no-trigger-ack", action="store_true",
                    help="serial gyro: answer a trigger (0x11) with its sample only, no 0x20 ack")
    ap.add_argument("--trace", action="store_true", help="log every frame received")
    args = ap.parse_args()

    os.makedirs(args.dir, exist_ok=True)
    table = Table(args.max_rate, args.accel, args.in_position_bounce)
    gyro = Gyro(table, args)
    mb = ModbusTable(table, args)
    line = LineTable(table, args, os.path.join(args.dir, "line"))
    sg = SerialGyro(gyro, args, os.path.join(args.dir, "serial_gyro"))
    can = CanGyro(gyro, args, os.path.join(args.dir, "can.sock"))

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    print(json.dumps({"modbus_tcp": "127.0.0.1:%d" % mb.port, "modbus_port": mb.port,
                      "line": line.pty.link, "serial_gyro": sg.pty.link, "can": can.path,
                      "pid": os.getpid(),
                      # "line" and "serial_gyro" are symlinks, stable across hang-ups: each
                      # hang-up closes the pty and re-points the link to a new one.
                      "stable_symlinks": ["line", "serial_gyro"]}), flush=True)
    while not stop.wait(0.2):
        pass
    log("modbus requests by function: %s" % " ".join(
        "%02d:%d" % kv for kv in sorted(mb.requests.items())))
    log("stopping: modbus reads %d, line POS? %d, latched samples %d, CAN frames sent %d, "
        "lost to a full receiver queue %d" % (mb.reads, line.pos_queries, gyro.latched,
                                               can.sent, can.overflows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
