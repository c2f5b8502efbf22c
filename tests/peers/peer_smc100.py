"""An independent peer of a Newport SMC100 single-axis controller (address 1) driving a
rotation stage in degrees (a URS-series stage), over a pty: 57600 baud, 8 data bits, no
parity, 1 stop bit, XON/XOFF in the manual (a pty ignores the line settings; a driver still
sets them), commands and replies terminated by CR LF. It shares the Table (peer_physics.py)
whose physical angle the gyro DAQ peers sense. Stdlib only.

Written from Newport's public documentation only, not from any gyrocal driver or protocol
file:
  * SMC100CC & SMC100PP User's Manual EDH0206En2042 (04/16), section 6.3 "Command Syntax"
    (manualslib.com/manual/1238858/Newport-Smc100cc.html?page=26): "nnAAxx", upper and lower
    case accepted, blanks ignored anywhere, executed on the CR LF terminator, one command a
    line, errors memorised for TE; section 6.4 (about 10 ms for a TP on address 1);
  * the TS reply "1TSabcdef" (abcd: the positioner error, 4 hex digits; ef: the controller
    state), as the Newport manuals state it for this command family (NPC1USB EDH0403En1010
    "TS - Get Positioner Error and Controller State") and drivers read it: QMI's
    Newport_Single_Axis_Motion_Controller (err_and_state[3:7], [7:9]; positioner error bits
    from the most significant: 80 W output power exceeded 0x0200, DC voltage too low 0x0100,
    wrong ESP stage 0x0080, homing time out 0x0040, following error 0x0020, short circuit
    0x0010, RMS current limit 0x0008, peak current limit 0x0004, positive end of run 0x0002,
    negative end of run 0x0001; TP answered as "1TP" + value, VE as "1VE model version");
  * the state codes 0A..10 NOT REFERENCED (from RESET, HOMING, CONFIGURATION, DISABLE,
    READY, MOVING, ESP stage error), 11 NOT REFERENCED from JOGGING, 14 CONFIGURATION,
    1E HOMING commanded from RS-232-C, 1F HOMING commanded by SMC-RC, 28 MOVING, 32..35
    READY from HOMING / MOVING / DISABLE / JOGGING, 3C..3E DISABLE from READY / MOVING /
    JOGGING, 46/47 JOGGING from READY / DISABLE, and the TE codes @, A..N, S, U..X, as the
    manual's tables are reproduced in public drivers (MagAOX smc100ccCtrl, yaqd-newport,
    QMI);
What the documentation left open and this peer chose is in tests/peers/VENDORS.md.
"""

import math
import threading
import time

from peer_common import PtyLink, log, now
from peer_vendor import PtyEnd, VendorFaults

# TE command error codes (the manual's table).
TE_TEXT = {
    "@": "No error",
    "A": "Unknown message code or floating point controller address",
    "B": "Controller address not correct",
    "C": "Parameter missing or out of range",
    "D": "Command not allowed",
    "E": "Home sequence already started",
    "G": "Displacement out of limits",
    "H": "Command not allowed in NOT REFERENCED state",
    "I": "Command not allowed in CONFIGURATION state",
    "J": "Command not allowed in DISABLE state",
    "K": "Command not allowed in READY state",
    "L": "Command not allowed in HOMING state",
    "M": "Command not allowed in MOVING state",
    "N": "Current position out of software limit",
}
STATE_TEXT = {
    "0A": "NOT REFERENCED from RESET", "0B": "NOT REFERENCED from HOMING",
    "0C": "NOT REFERENCED from CONFIGURATION", "0D": "NOT REFERENCED from DISABLE",
    "0E": "NOT REFERENCED from READY", "0F": "NOT REFERENCED from MOVING",
    "10": "NOT REFERENCED ESP stage error", "11": "NOT REFERENCED from JOGGING",
    "14": "CONFIGURATION", "1E": "HOMING commanded from RS-232-C",
    "1F": "HOMING commanded by SMC-RC", "28": "MOVING", "32": "READY from HOMING",
    "33": "READY from MOVING", "34": "READY from DISABLE", "35": "READY from JOGGING",
    "3C": "DISABLE from READY", "3D": "DISABLE from MOVING", "3E": "DISABLE from JOGGING",
    "46": "JOGGING from READY", "47": "JOGGING from DISABLE",
    # Later firmware and the CONEX-CC tables (QMI) give 36..38 as READY T from READY /
    # TRACKING / DISABLE T, 3F DISABLE from READY T, 46/47 TRACKING. This peer has neither
    # jogging nor tracking and never enters 11, 35..38, 3E, 3F, 46 or 47.
}
POS_ERR_FOLLOWING = 0x0020

STAGE = "URS100BCC"  # a Newport rotation stage (degrees), as ID? names it (the peer's)
VERSION = "SMC100CC 3.0.1"  # "1VE" + model + version (QMI reads the two words)
REF_PHYSICAL_DEG = 3.0  # the home switch (MZ switch and index), in the physical angle
HOME_RATE = 10.0  # deg/s of the home search (OR)
RESET_S = 0.3  # RS: the controller reboots and ignores input meanwhile (the peer's figure)


def fmt(x):
    return "%.6f" % x


def not_referenced(state):
    return state in ("0A", "0B", "0C", "0D", "0E", "0F", "10", "11")


def ready(state):
    return state in ("32", "33", "34", "35")


def disabled(state):
    return state in ("3C", "3D", "3E")


class Smc100:
    """The controller behind one PtyLink; its reader thread calls on_bytes."""

    def __init__(self, table, args, pty_path):
        self.table = table
        self.args = args
        self.lock = threading.RLock()
        self.faults = VendorFaults("smc100", args)
        self.state = "0A"  # NOT REFERENCED from RESET after power-on
        self.pos_err = 0
        self.te = "@"  # the memorised command error; TE reads and clears it
        self.velocity = min(20.0, args.max_rate)
        self.sl = -args.vendor_travel_deg
        self.sr = args.vendor_travel_deg
        self.target = 0.0
        self.halting = False  # ST during a move or a home search
        self.moves = 0  # PA and PR accepted, for --vendor-following-error-at-move
        self.booting_until = 0.0
        self.requests = 0
        self.buf = b""
        self.pty = PtyLink("smc100", pty_path)
        self.end = PtyEnd(self.pty)
        threading.Thread(target=self.pty.run, args=(self.on_bytes,), daemon=True).start()

    # -- framing ----------------------------------------------------------------------------
    def on_bytes(self, data):
        if data is None:
            self.buf = b""
            return
        # XON (0x11) and XOFF (0x13) are the line's flow control, not command characters; a
        # pty never overruns at these rates, so XOFF is not honoured (VENDORS.md).
        self.buf += data.replace(b"\x11", b"").replace(b"\x13", b"")
        while b"\n" in self.buf:
            line, self.buf = self.buf.split(b"\n", 1)
            if time.monotonic() < self.booting_until:
                log("smc100: %r lost, the controller is rebooting" % line)
                continue
            if not line.endswith(b"\r"):
                # Commands execute on CR LF (manual 6.3); a bare LF does not end one.
                log("smc100: %r not terminated by CR LF: ignored" % line)
                continue
            text = line[:-1].decode("latin-1")
            if self.request(text):
                self.buf = b""
                return

    def request(self, text):
        """Execute one command line and answer it; True when the link hung up after it."""
        self.faults.before_request()
        with self.lock:
            self.requests += 1
            self.update()
            parsed = self.parse(text)
            if parsed is None:
                return False
            word, param = parsed
            reply = self.handle(word, param)
        if self.args.trace:
            log("smc100 rx %r -> %r" % (text, reply))
        if self.faults.hangs_up_after(word):
            log("smc100: %r executed (its reply would be %r); hanging up" % (text, reply))
            self.end.hang_up(self.faults.hangup_down_s)
            return True
        if reply is not None:
            self.faults.send(self.end, (reply + "\r\n").encode("latin-1"))
        return False

    def parse(self, text):
        """(command, parameter) of a line addressed to this controller, None otherwise.
        Blanks are ignored anywhere and case does not matter (manual 6.3)."""
        s = "".join(text.split()).upper()
        i = 0
        while i < len(s) and (s[i].isdigit() or s[i] == "."):
            i += 1
        addr, rest = s[:i], s[i:]
        if not addr:
            self.te = "B"  # address missing
            return None
        if "." in addr:
            self.te = "A"  # floating point controller address
            return None
        if int(addr) != 1:
            return None  # another controller on the RS-485 chain: not for this one
        if len(rest) < 2 or not rest[:2].isalpha():
            self.te = "A"
            return None
        return rest[:2], rest[2:]

    # -- state ------------------------------------------------------------------------------
    def update(self):
        """State changes that happen on their own: a move or a home search ends."""
        if self.state == "28" and not self.table.moving():
            self.state = "33"  # READY from MOVING
            self.halting = False
        elif self.state == "1E" and not self.table.moving():
            if self.halting:
                self.state = "0B"  # NOT REFERENCED from HOMING (ST during the search)
                self.halting = False
            else:
                with self.table.lock:
                    self.table.zero_offset = self.table.physical()
                    self.table.target = 0.0
                self.target = 0.0
                self.state = "32"  # READY from HOMING, position 0 at home
                log("smc100: home search done; position 0 at home")

    def position(self):
        return self.table.sample()[0]

    def not_allowed(self):
        """The TE code for a motion command refused in the current state."""
        if not_referenced(self.state):
            return "H"
        if self.state == "14":
            return "I"
        if disabled(self.state):
            return "J"
        if self.state == "1E":
            return "L"
        if self.state == "28":
            return "M"
        return "D"

    def error(self, code):
        if self.args.trace:
            log("smc100: error %s (%s)" % (code, TE_TEXT.get(code, "?")))
        self.te = code
        return None  # no reply: errors are read with TE

    # -- commands ---------------------------------------------------------------------------
    def number(self, param, lo, hi):
        try:
            v = float(param)
        except ValueError:
            return None
        return v if math.isfinite(v) and lo <= v <= hi else None

    def handle(self, cmd, p):
        if cmd == "ID":
            return "1ID" + STAGE if p == "?" else self.error("C" if p else "D")
        if cmd == "VE":
            return "1VE " + VERSION
        if cmd == "TS":
            return "1TS%04X%s" % (self.pos_err, self.state)
        if cmd == "TE":
            code, self.te = self.te, "@"
            return "1TE" + code
        if cmd == "TP":
            return "1TP" + fmt(self.position())
        if cmd == "TH":
            return "1TH" + fmt(self.target)
        if cmd == "OR":
            return self.home()
        if cmd == "PA":
            if p == "?":
                return "1PA" + fmt(self.target)
            v = self.number(p, -1e12, 1e12)
            if v is None:
                return self.error("C")
            return self.move(v, "C")
        if cmd == "PR":
            v = self.number(p, -1e12, 1e12)
            if v is None:
                return self.error("C")
            return self.move(self.target + v, "G")
        if cmd == "ST":
            if self.state in ("28", "1E"):
                # Decelerates at the AC acceleration; the setpoint (TH) becomes the point
                # where the ramp ends.
                self.table.halt()
                self.halting = True
                self.target = self.table.rest_position()
            return None
        if cmd == "MM":
            return self.disable(p)
        if cmd == "RS":
            return self.reset()
        if cmd in ("VA", "AC", "SL", "SR"):
            return self.setting(cmd, p)
        return self.error("A")

    def setting(self, cmd, p):
        value = {"VA": self.velocity, "AC": self.table.accel, "SL": self.sl, "SR": self.sr}
        if p == "?":
            return "1%s%s" % (cmd, fmt(value[cmd]))
        if self.state == "28" or self.state == "1E":
            return self.error(self.not_allowed())
        ranges = {"VA": (1e-6, self.args.max_rate), "AC": (1e-6, 1e12), "SL": (-1e12, 0.0),
                  "SR": (0.0, 1e12)}
        v = self.number(p, *ranges[cmd])
        if v is None:
            return self.error("C")
        if cmd == "VA":
            self.velocity = v
        elif cmd == "AC":
            self.table.set_accel(v)  # at rest here: MOVING and HOMING were refused above
        elif cmd == "SL":
            self.sl = v
        else:
            self.sr = v
        return None

    def home(self):
        if self.state == "1E":
            return self.error("E")  # home sequence already started
        if ready(self.state):
            return self.error("K")
        if not not_referenced(self.state):
            return self.error(self.not_allowed())
        res = self.table.move_to(REF_PHYSICAL_DEG - self.table.zero_offset,
                                 min(HOME_RATE, self.args.max_rate))
        if res:
            return self.error("V")  # error during command execution
        self.pos_err = 0
        self.halting = False
        self.state = "1E"
        return None

    def move(self, target, limit_code):
        if not ready(self.state):
            return self.error(self.not_allowed())
        if not self.sl <= target <= self.sr:
            return self.error(limit_code)
        if self.table.move_to(target, self.velocity):
            return self.error("V")
        self.target = target
        self.state = "28"
        self.halting = False
        self.moves += 1
        if self.moves == self.args.vendor_following_error_at_move:
            self.arm_following_error()
        return None

    def disable(self, p):
        if p not in ("0", "1"):
            return self.error("C")
        if p == "0":  # enter DISABLE (from READY)
            if ready(self.state):
                self.state = "3C"
            elif not disabled(self.state):
                return self.error(self.not_allowed())
            return None
        if disabled(self.state):  # leave DISABLE: READY from DISABLE, the servo on again
            self.state = "34"
            self.pos_err &= ~POS_ERR_FOLLOWING
            self.target = self.position()
            return None
        if ready(self.state):
            return None
        return self.error(self.not_allowed())

    def reset(self):
        """RS: the controller reboots (RESET_S without answering) into NOT REFERENCED from
        RESET; the motor stops where it is and the position counts from there."""
        self.table.stop()
        with self.table.lock:
            self.table.zero_offset = self.table.physical()
        self.state = "0A"
        self.pos_err = 0
        self.te = "@"
        self.target = 0.0
        self.halting = False
        self.booting_until = time.monotonic() + RESET_S
        log("smc100: reset; rebooting for %.1f s" % RESET_S)
        return None

    def arm_following_error(self):
        """--vendor-following-error-at-move: this move stops half way (at half its profile's
        time), the following-error bit (0x0020) is set and the controller goes to DISABLE
        from MOVING (3D), where it stays until MM1."""
        seg = self.table.seg
        t0, tt = self.table.move_time()
        if t0 is None or tt <= 0:
            return

        def fire():
            with self.lock:
                if self.table.seg is not seg or self.state != "28":
                    return
                self.table.stop()
                self.pos_err |= POS_ERR_FOLLOWING
                self.state = "3D"
                log("smc100: following error at %.6f deg (move #%d): TS %04X3D"
                    % (self.position(), self.moves, self.pos_err))

        timer = threading.Timer(max(0.0, t0 + tt / 2 - now()), fire)
        timer.daemon = True
        timer.start()
