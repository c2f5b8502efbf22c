"""The peer's physics (peer_station.py): one table and the DAQ's counter on its angle. Stdlib
only."""

import math
import threading

from peer_common import log, now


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

    def __init__(self, max_rate, accel, bounce=False, latch=True):
        self.bounce = bounce
        # latch=False: a controller without a position latch (PI GCS 2.0, Newport SMC100;
        # tests/peers/VENDORS.md): do_latch is refused as not supported (3).
        self.has_latch = latch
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
        self.latches = []  # the latch FIFO: (id, position, time, status), newest first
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
        if kind == "decel":
            # A smooth halt (PI's HLT, the SMC100's ST): from velocity v0 down to rest at the
            # acceleration limit, x = |v0| dt - a dt^2 / 2 until dt = |v0| / a.
            _, t0, p0, v0 = self.seg
            a = self.accel
            s = 1.0 if v0 >= 0 else -1.0
            td = abs(v0) / a
            dt = min(max(t - t0, 0.0), td)
            x = abs(v0) * dt - 0.5 * a * dt * dt
            return p0 + s * x, s * (abs(v0) - a * dt), dt < td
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

    def halt(self):
        """Decelerate to rest at the acceleration limit (not cut short: the profile is
        abandoned, arrived_ok goes false). Returns the time the table will be at rest."""
        with self.lock:
            t = now()
            p, v, moving = self._state(t)
            if not moving or v == 0.0:
                self._freeze(t)
                return t
            self.arrived_ok = False
            self.seg = ("decel", t, p, v)
            return t + abs(v) / self.accel

    def set_accel(self, accel):
        """A new acceleration limit, at rest only (1 while moving). The segment that brought
        the table to rest is replaced by a rest segment first: its positions are computed
        with the limit, and a finished ramp recomputed with another would move the table."""
        with self.lock:
            t = now()
            if self._state(t)[2]:
                return 1
            self._freeze(t)
            self.accel = accel
            return 0

    def rest_position(self):
        """The reported position where the current segment comes to rest (a move's end, a
        halt's end, where the table stands); None while it spins."""
        with self.lock:
            kind = self.seg[0]
            if kind == "move":
                return self.seg[3] - self.zero_offset
            if kind == "decel":
                _, _, p0, v0 = self.seg
                return p0 + math.copysign(v0 * v0 / (2 * self.accel), v0) - self.zero_offset
            if kind == "rest":
                return self.seg[2] - self.zero_offset
            return None

    def moving(self, t=None):
        with self.lock:
            return self._state(now() if t is None else t)[2]

    def move_time(self):
        """(start time, seconds) of the current move segment's profile; (None, 0) when the
        table is not on a move segment."""
        with self.lock:
            if self.seg[0] != "move":
                return None, 0.0
            return self.seg[1], self._profile(self.seg)[5]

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

    FIFO_KEPT = 64

    def do_latch(self, trig_id):
        with self.lock:
            if not self.has_latch:
                return 3
            pos, _, st, t = self.sample()
            self.latch = (trig_id, pos, t)
            self.latches.insert(0, (trig_id, pos, t, st))
            del self.latches[self.FIFO_KEPT:]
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

    def make_sample(self, trig_id, latched, at=None):
        """A dict describing one sample; the next sequence number is taken. `at` is the
        moment the DAQ sampled (now() when None): a streamed sample is taken on the DAQ's own
        clock, whenever it is sent."""
        with self.lock:
            t = now() if at is None else at
            raw = self.raw_counts(t)
            self.seq += 1
            status = 0x01 if latched else 0x02
            n = None
            if latched and getattr(self.args, "table_latch_input", False):
                # The trigger line goes on to the table's latch input: the same instant.
                self.table.do_latch(trig_id)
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
