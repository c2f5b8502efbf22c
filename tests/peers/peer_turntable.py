"""The peer's turntable links (peer_station.py): Modbus TCP (config/protocols/
turntable-modbus.yaml) and the ASCII line protocol on a pty, both on one Table. Stdlib only."""

import socket
import struct
import threading
import time

from peer_common import PtyLink, log, parse_hangup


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
    RW = range(100, 113)
    # docs/protocols.md "The latch FIFO": latch_fifo_depth at 113, latch_fifo_time_s at
    # 114-117, entry k (trigger id uint32, position float64, latch time float64, status
    # uint16: 11 registers) at 118 + 11 k, entry 0 the newest, an empty entry all 0.
    FIFO_DEPTH = 10
    FIFO_ENTRY = 118
    FIFO_STRIDE = 11

    def __init__(self, table, args):
        self.table = table
        self.args = args
        # Without the FIFO the map ends at 112: a read of 113 answers exception 02.
        self.NREG = (113 if getattr(args, "modbus_no_fifo", False)
                     else self.FIFO_ENTRY + self.FIFO_DEPTH * self.FIFO_STRIDE)
        self.lock = threading.Lock()
        self.gateway = threading.Lock()  # --modbus-latency-ms: one request at a time
        self.cmd = [0] * 13  # registers 100..112
        self.last_seq = 0
        self.result = 0
        self.ack = 0
        self.port = args.modbus_port
        self.listen()
        # --modbus-outage T:D[:KIND]: the link dies T s after the first request, for D s.
        self.outage = parse_outage(args.modbus_outage)
        self.first_rx = threading.Event()
        self.link_up = threading.Event()  # cleared while a silent outage lasts
        self.link_up.set()
        self.conns = set()
        self.conns_lock = threading.Lock()
        if self.outage:
            threading.Thread(target=self.outage_loop, daemon=True).start()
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
        if self.NREG > 113:
            r[113] = self.FIFO_DEPTH
            r[114:118] = f64_words(t)
            for k, (fid, fpos, ft, fst) in enumerate(tb.latches[:self.FIFO_DEPTH]):
                a = self.FIFO_ENTRY + k * self.FIFO_STRIDE
                r[a:a + 2] = u32_words(fid)
                r[a + 2:a + 6] = f64_words(fpos)
                r[a + 6:a + 10] = f64_words(ft)
                r[a + 10] = fst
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

    def listen(self):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", self.port))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]

    def accept_loop(self):
        sock = self.sock
        while True:
            try:
                conn, _ = sock.accept()
            except OSError:
                return
            with self.conns_lock:
                self.conns.add(conn)
            threading.Thread(target=self.serve, args=(conn,), daemon=True).start()

    def outage_loop(self):
        """--modbus-outage: "refuse", a gateway switched off: every connection is closed and
        a connect is refused until the link is back (the same port). "silent", a cable
        pulled: nothing is answered, and a request sent meanwhile is acted on and answered
        only when the link is back (TCP delivers it late), the connections left open."""
        t, d, kind = self.outage
        self.first_rx.wait()
        time.sleep(t)
        log("modbus: link down (%s) for %.1f s" % (kind, d))
        if kind == "silent":
            self.link_up.clear()
            time.sleep(d)
            log("modbus: link back")
            self.link_up.set()  # after the log line: a late reply never precedes it
            return
        try:
            self.sock.shutdown(socket.SHUT_RDWR)  # wakes the accept
        except OSError:
            pass
        self.sock.close()
        with self.conns_lock:
            conns, self.conns = list(self.conns), set()
        for c in conns:
            try:
                c.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            c.close()
        time.sleep(d)
        # Logged before it listens: a connect can succeed the instant it does.
        log("modbus: link back")
        self.listen()
        threading.Thread(target=self.accept_loop, daemon=True).start()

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
                self.first_rx.set()
                self.link_up.wait()  # a silent outage: held on the wire until it is back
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
            with self.conns_lock:
                self.conns.discard(conn)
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
        # The option may be given more than once (TRG:3 and MVR): each hangs up once.
        self.hangup_on = {parse_hangup_on(text) for text in args.line_hangup_on or ()}
        self.hangup_seen = {}  # request word -> how many received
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
            word = payload.split()[0].upper() if payload.split() else ""
            if self.hangup_on:
                self.hangup_seen[word] = self.hangup_seen.get(word, 0) + 1
                hang_up = (word, self.hangup_seen[word]) in self.hangup_on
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


def parse_outage(text):
    """T:D or T:D:KIND (refuse, the default, or silent) -> (T, D, KIND); None without it."""
    if not text:
        return None
    parts = text.split(":")
    kind = parts[2] if len(parts) > 2 else "refuse"
    if kind not in ("refuse", "silent"):
        raise ValueError("outage kind %r: refuse or silent" % kind)
    return float(parts[0]), float(parts[1]), kind


def parse_hangup_on(text):
    """CMD or CMD:N (N >= 1) -> (CMD, N); None without the option."""
    if not text:
        return None
    cmd, _, n = text.partition(":")
    return cmd.upper(), int(n) if n else 1
