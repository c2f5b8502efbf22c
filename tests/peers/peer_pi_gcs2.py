"""An independent peer of a PI (Physik Instrumente) controller speaking GCS 2.0 for one
rotation axis, over TCP (PI's Ethernet port, 50000 on a real controller; here 127.0.0.1 on an
ephemeral port or --pi-port) and over a pty, both on one controller state and one Table
(peer_physics.py), whose physical angle the gyro DAQ peers sense. Stdlib only.

Written from PI's public documentation only, not from any gyrocal driver or protocol file:
  * PIPython 2.13.0.2 (github.com/PI-PhysikInstrumente/PIPython, pipython-2.13.0.2.tar.gz):
    pidevice/gcsmessages.py (endofanswer: an answer ends at LF not preceded by a space; a
    command longer than one character gets LF appended; ERR? after commands),
    pidevice/common/gcsbasecommands.py (qPOS "axis=value" answers, HLT and STP set error 10,
    qERR parses one integer), pidevice/gcs2/gcs2commands.py (#5 = chr(5) parsed as hex,
    #7 = chr(7) answered by chr(177) ready / chr(176) not ready, #24 = chr(24) stop all),
    samples/advanced/connect_socket.py (TCP port 50000), samples/simplemove.py (SVO, FRF);
  * Micro-Manager DeviceAdapters/PI_GCS_2/PIGCSCommands.cpp (SVO, FRF, POS?, MOV, VEL, HLT,
    STP, ERR? after each command, #7 compared with 128 + '1', #5 one answer line);
  * PI's controller error list PIControllerErrors.h (errors 0, 1, 2, 5, 7, 8, 10, 15, 17,
    1024 with their texts);
  * PI MS249E, C-863.12 Mercury manual, GCS commands: #5 "bit-encoded and returned as the
    hexadecimal sum" (1 = first axis in motion), #7 B1h ready / B0h not ready "e.g. doing a
    reference move", POS, TMN?/TMX?, on-target only in closed loop (servo on); PZ285EN
    (E-871) #5/#7 the same.
What the documentation left open and this peer chose is in tests/peers/VENDORS.md.
"""

import math
import threading

from peer_common import PtyLink, log, now
from peer_vendor import PtyEnd, TcpServer, VendorFaults

# PI controller error codes (PIControllerErrors.h) for the faults this peer models.
ERR_TEXT = {
    0: "No error",
    1: "Parameter syntax error",
    2: "Unknown command",
    5: "Unallowable move attempted on unreferenced axis, or move attempted with servo off",
    7: "Position out of limits",
    8: "Velocity out of limits",
    10: "Controller was stopped by command",
    15: "Invalid axis identifier",
    17: "Parameter out of range",
    93: "This command is not allowed while the affected axis or its master is in motion.",
    1024: "Motion error: position error too large, servo is switched off automatically",
}
PI_CNTR_PARAM_SYNTAX = 1
PI_CNTR_UNKNOWN_COMMAND = 2
PI_CNTR_MOVE_WITHOUT_REF_OR_NO_SERVO = 5
PI_CNTR_POS_OUT_OF_LIMITS = 7
PI_CNTR_VEL_OUT_OF_LIMITS = 8
PI_CNTR_STOP = 10
PI_CNTR_INVALID_AXIS_IDENTIFIER = 15
PI_CNTR_PARAM_OUT_OF_RANGE = 17
PI_CNTR_CMD_NOT_ALLOWED_WHILE_AXIS_IN_MOTION = 93
PI_CNTR_MOTION_ERROR = 1024

IDN = "(c)2026 Physik Instrumente (PI) GmbH & Co. KG, C-863.12, 0126000001, 01.02.03"
STAGE = "M-060.DG"  # a PI rotation stage name as CST? gives it (the peer's choice)
REF_PHYSICAL_DEG = 3.0  # the reference switch, in the table's physical angle
REF_RATE = 10.0  # deg/s of the reference move (FRF)
# Single-character commands, acted on without LF, and the names PI's manuals give them.
SINGLE = {0x05: "\x05", 0x07: "\x07", 0x18: "\x18"}
SINGLE_NAME = {"\x05": "#5", "\x07": "#7", "\x18": "#24"}


def fmt(x):
    return "%.7f" % x


class PiGcs2:
    """The controller: one axis named args.pi_axis, its servo, reference and error state,
    reached over a TcpServer and a PtyLink. Each link's reader thread calls on_bytes; one
    lock serialises requests across links, as a controller's command parser does."""

    def __init__(self, table, args, pty_path):
        self.table = table
        self.args = args
        self.axis = args.pi_axis
        self.lock = threading.RLock()
        self.faults = VendorFaults("pi_gcs2", args)
        self.servo = False  # servo off at power-on (PIPython's startup switches it on)
        self.referenced = False
        self.referencing = False
        self.error = 0  # the last error; ERR? answers it and resets it to 0
        self.velocity = min(20.0, args.max_rate)
        self.tmn = -args.vendor_travel_deg
        self.tmx = args.vendor_travel_deg
        self.target = 0.0
        self.moves = 0  # MOV and MVR accepted, for --vendor-following-error-at-move
        self.motion_error = False
        self.requests = 0
        self.tcp = TcpServer("pi_gcs2 tcp", args.pi_port, self.make_parser)
        self.pty = PtyLink("pi_gcs2_pty", pty_path)
        self.pty_end = PtyEnd(self.pty)
        pty_parser = self.make_parser(self.pty_end)
        threading.Thread(target=self.pty.run, args=(pty_parser,), daemon=True).start()

    # -- framing ----------------------------------------------------------------------------
    def make_parser(self, end):
        """A byte parser for one link: LF-terminated lines (a CR before the LF is ignored),
        and the single-character commands #5, #7 and #24 acted on as they arrive."""
        state = {"buf": b""}

        def on_bytes(data):
            if data is None:
                state["buf"] = b""
                return
            for b in data:
                if b in SINGLE:
                    if self.request(end, SINGLE[b]):
                        return  # hung up: what followed is lost with the link
                elif b == 0x0A:
                    line, state["buf"] = state["buf"], b""
                    text = line.rstrip(b"\r").decode("latin-1").strip()
                    if text and self.request(end, text):
                        return
                else:
                    state["buf"] += bytes([b])
                    if len(state["buf"]) > 4096:
                        state["buf"] = b""  # PI_CNTR_COMMAND_TOO_LONG territory: dropped

        return on_bytes

    def request(self, end, text):
        """Execute one request and answer it; True when the link hung up after it."""
        self.faults.before_request()
        word = SINGLE_NAME.get(text) or text.split()[0].upper()
        with self.lock:
            self.requests += 1
            self.update()
            lines = self.handle(text)
        if self.args.trace:
            log("pi_gcs2 %s rx %r -> %r" % (end.kind, SINGLE_NAME.get(text, text), lines))
        if self.faults.hangs_up_after(word):
            log("pi_gcs2: %r executed (its reply would be %r); hanging up" % (text, lines))
            end.hang_up(self.faults.hangup_down_s)
            return True
        if lines is None:
            return False
        if isinstance(lines, bytes):
            self.faults.send(end, lines)
            return False
        # A multi-line answer: every line but the last ends with a space before its LF
        # (PIPython gcsmessages.endofanswer).
        self.faults.send(end, (" \n".join(lines) + "\n").encode("latin-1"))
        return False

    # -- state ------------------------------------------------------------------------------
    def moving(self):
        return self.table.moving()

    def update(self):
        """Complete a reference move whose profile has ended: the axis is referenced and its
        position there is 0 (PI's default value at the reference switch)."""
        if self.referencing and not self.moving():
            self.referencing = False
            self.referenced = True
            with self.table.lock:
                self.table.zero_offset = self.table.physical()
                self.table.target = 0.0
            self.target = 0.0
            log("pi_gcs2: reference move done; position 0 at the switch")

    def set_error(self, code):
        if self.args.trace:
            log("pi_gcs2: error %d (%s)" % (code, ERR_TEXT.get(code, "?")))
        self.error = code
        return None  # no answer: errors are read with ERR? only

    def position(self):
        return self.table.sample()[0]

    def on_target(self):
        # On-target detection only in closed loop (MS249E): servo on, at rest, at the target.
        # The settling window is the peer's: 1e-7 deg (0.00036 arcsec) around the target.
        if not self.servo or self.moving() or self.referencing or self.motion_error:
            return False
        return abs(self.position() - self.target) <= 1e-7

    # -- commands ---------------------------------------------------------------------------
    def axes_of(self, args):
        """The axes a query names (none: all of them); None with error 15 on an unknown id."""
        if not args:
            return [self.axis]
        for a in args:
            if a != self.axis:
                self.set_error(PI_CNTR_INVALID_AXIS_IDENTIFIER)
                return None
        return args

    def pairs(self, args):
        """(axis, value) pairs of a setting command; None with the error set otherwise."""
        if not args or len(args) % 2:
            self.set_error(PI_CNTR_PARAM_SYNTAX)
            return None
        out = []
        for i in range(0, len(args), 2):
            if args[i] != self.axis:
                self.set_error(PI_CNTR_INVALID_AXIS_IDENTIFIER)
                return None
            try:
                v = float(args[i + 1])
            except ValueError:
                self.set_error(PI_CNTR_PARAM_SYNTAX)
                return None
            if not math.isfinite(v):
                self.set_error(PI_CNTR_PARAM_SYNTAX)
                return None
            out.append((args[i], v))
        return out

    def handle(self, text):
        parts = text.split()
        cmd, a = parts[0], parts[1:]
        ucmd = cmd.upper()
        if ucmd == "*IDN?":
            return [IDN]
        if ucmd == "ERR?":
            code, self.error = self.error, 0
            return ["%d" % code]
        # The text "#5" (two characters) is no command: an unknown one (error 2).
        if cmd == "\x05":
            return ["%X" % (1 if self.moving() else 0)]
        if cmd == "\x07":
            # B0h while a reference move runs, B1h otherwise (MS249E).
            return bytes([0xB0 if self.referencing else 0xB1, 0x0A])
        if cmd == "\x18" or ucmd == "STP":
            return self.stop(smooth=False)
        if ucmd == "VER?":
            # A multi-line answer (the continuation convention); the lines are the peer's.
            return [IDN, "FW_ARM: V01.02.03", "PIPeer: gyrocal tests/peers/peer_pi_gcs2.py"]
        if ucmd == "SAI?":
            return [self.axis]
        if ucmd == "CSV?":
            return ["2.0"]  # the GCS syntax version (Micro-Manager's qCSV reads a number)
        queries = {"POS?": lambda: fmt(self.position()),
                   "MOV?": lambda: fmt(self.target),
                   "ONT?": lambda: "1" if self.on_target() else "0",
                   "SVO?": lambda: "1" if self.servo else "0",
                   "FRF?": lambda: "1" if self.referenced else "0",
                   "VEL?": lambda: fmt(self.velocity),
                   "ACC?": lambda: fmt(self.table.accel),
                   "TMN?": lambda: fmt(self.tmn),
                   "TMX?": lambda: fmt(self.tmx),
                   "CST?": lambda: STAGE}
        if ucmd in queries:
            axes = self.axes_of(a)
            if axes is None:
                return None
            return ["%s=%s" % (ax, queries[ucmd]()) for ax in axes]
        if ucmd == "HLT":
            if self.axes_of(a) is None:
                return None
            return self.stop(smooth=True)
        if ucmd == "FRF":
            if self.axes_of(a) is None:
                return None
            return self.reference()
        if ucmd in ("SVO", "MOV", "MVR", "VEL", "ACC"):
            pairs = self.pairs(a)
            if pairs is None:
                return None
            _, v = pairs[-1]
            return {"SVO": self.set_servo, "MOV": self.move_to, "MVR": self.move_by,
                    "VEL": self.set_velocity, "ACC": self.set_accel}[ucmd](v)
        return self.set_error(PI_CNTR_UNKNOWN_COMMAND)

    def set_servo(self, v):
        if v not in (0.0, 1.0):
            return self.set_error(PI_CNTR_PARAM_OUT_OF_RANGE)
        on = v == 1.0
        if not on and self.moving():
            self.table.stop()  # open loop: the motion ends where it is
            self.referencing = False
        self.servo = on
        if on:
            self.motion_error = False
            self.target = self.position()
        return None

    def set_velocity(self, v):
        if not 0.0 < v <= self.args.max_rate:
            return self.set_error(PI_CNTR_VEL_OUT_OF_LIMITS)
        self.velocity = v
        return None

    def set_accel(self, a):
        """ACC: the acceleration (and deceleration: the table has one limit) of the next
        moves; not while the axis moves, where the profile under way depends on it."""
        if not 0.0 < a <= 1e6:
            return self.set_error(PI_CNTR_PARAM_OUT_OF_RANGE)
        if self.table.set_accel(a):
            return self.set_error(PI_CNTR_CMD_NOT_ALLOWED_WHILE_AXIS_IN_MOTION)
        return None

    def reference(self):
        if not self.servo:
            return self.set_error(PI_CNTR_MOVE_WITHOUT_REF_OR_NO_SERVO)
        if self.moving():
            self.table.stop()
        # The reference move runs at REF_RATE to the switch; update() completes it.
        res = self.table.move_to(REF_PHYSICAL_DEG - self.table.zero_offset,
                                 min(REF_RATE, self.args.max_rate))
        if res:
            return self.set_error(PI_CNTR_MOVE_WITHOUT_REF_OR_NO_SERVO)
        self.referenced = False
        self.referencing = True
        return None

    def move_to(self, target):
        if not self.servo or not self.referenced:
            return self.set_error(PI_CNTR_MOVE_WITHOUT_REF_OR_NO_SERVO)
        if not self.tmn <= target <= self.tmx:
            return self.set_error(PI_CNTR_POS_OUT_OF_LIMITS)
        if self.moving():
            # A real controller re-plans from the current velocity; the peer's profiles start
            # from rest, so it stops the axis at once and starts the new move from there
            # (VENDORS.md, "MOV during a move").
            self.table.stop()
        res = self.table.move_to(target, self.velocity)
        if res:
            return self.set_error(PI_CNTR_PARAM_OUT_OF_RANGE)
        self.target = target
        self.moves += 1
        if self.moves == self.args.vendor_following_error_at_move:
            self.arm_following_error()
        return None

    def move_by(self, delta):
        # MVR moves relative to the current target (PI: "Move relative to current target").
        return self.move_to(self.target + delta)

    def stop(self, smooth):
        """HLT (smooth) or STP / #24 (abrupt); both set error 10 (gcsbasecommands.py). The
        target becomes the position the axis stops at, so ONT? reads 1 once it is at rest."""
        if smooth:
            self.table.halt()
        else:
            self.table.stop()
        if self.referencing:
            self.referencing = False  # a cut reference move leaves the axis unreferenced
        with self.table.lock:
            self.target = self.table.rest_position()  # where a smooth halt's ramp ends
            self.table.target = self.target
        return self.set_error(PI_CNTR_STOP)

    def arm_following_error(self):
        """--vendor-following-error-at-move: this move stops half way (the profile is
        symmetric, so at half its time), the servo switches off and error 1024 is set."""
        seg = self.table.seg
        t0, tt = self.table.move_time()
        if t0 is None or tt <= 0:
            return

        def fire():
            with self.lock:
                if self.table.seg is not seg:
                    return
                self.table.stop()
                self.servo = False
                self.motion_error = True
                self.error = PI_CNTR_MOTION_ERROR
                log("pi_gcs2: following error at %.6f deg (move #%d): servo off, error %d"
                    % (self.position(), self.moves, PI_CNTR_MOTION_ERROR))

        timer = threading.Timer(max(0.0, t0 + tt / 2 - now()), fire)
        timer.daemon = True
        timer.start()
