"""The peer's gyro DAQ links (peer_station.py): the framed serial protocol on a pty and CAN
frames on an AF_UNIX SOCK_SEQPACKET socket path, both on one Gyro. Stdlib only."""

import os
import socket
import struct
import threading
import time

from peer_common import PtyLink, log, parse_hangup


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
        self.overrun_frames = 0
        threading.Thread(target=self.pty.run, args=(self.on_bytes,), daemon=True).start()
        if args.serial_stream_hz:
            # --serial-stream-hz: streaming from power-on, unasked, into a line nobody may
            # read yet: what the pty cannot take is lost (an overrun), never waited for.
            log("serial_gyro: streaming %d Hz unasked, as after power-on, until a stream stop"
                % args.serial_stream_hz)
            self.streamer.start(args.serial_stream_hz)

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
        elif self.args.serial_stream_hz:
            if self.pty.write_nowait(fr):
                self.overrun_frames += 1
                if self.overrun_frames in (1, 10, 100, 1000) or self.overrun_frames % 10000 == 0:
                    log("serial_gyro: line full, %d streamed frames cut or lost so far"
                        % self.overrun_frames)
            return
        self.pty.write(fr)

    def ack(self, ftype, result=0):
        self.pty.write(frame(0x20, bytes([ftype, result])))

    def on_bytes(self, data):
        if data is None:
            # A hang-up: this DAQ is powered through the adapter (the peer's model since the
            # serial reconnect), so it comes back as after power-on.
            self.buf = b""
            self.streamer.stop()
            if self.args.serial_stream_hz:
                self.streamer.start(self.args.serial_stream_hz)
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
        self.listen()
        self.streamer = Streamer(gyro, self.send_sample)
        # --can-outage T:D: T s after the first connect the link dies for D s (an adapter
        # pulled): every client is closed and a connect is refused; the DAQ runs on
        # meanwhile (a stream goes on, its frames reach no one), then listens again.
        self.outage = parse_hangup(args.can_outage)
        self.first_connect = threading.Event()
        if self.outage:
            threading.Thread(target=self.outage_loop, daemon=True).start()
        threading.Thread(target=self.accept_loop, daemon=True).start()
        threading.Thread(target=self.heartbeat, daemon=True).start()

    def listen(self):
        try:
            os.unlink(self.path)
        except FileNotFoundError:
            pass
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.sock.bind(self.path)
        self.sock.listen(8)

    def outage_loop(self):
        t, d = self.outage
        self.first_connect.wait()
        time.sleep(t)
        log("can: link down for %.1f s" % d)
        try:
            self.sock.shutdown(socket.SHUT_RDWR)  # wakes the accept
        except OSError:
            pass
        self.sock.close()
        with self.clock:
            clients, self.clients = self.clients, []
        for c in clients:
            try:
                c.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        time.sleep(d)
        # Logged before it listens: a connect can succeed the instant it does.
        log("can: link back")
        self.listen()
        threading.Thread(target=self.accept_loop, daemon=True).start()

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
        sock = self.sock
        while True:
            try:
                conn, _ = sock.accept()
            except OSError:
                return
            self.first_connect.set()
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
