"""`gyrocal preflight` end to end (issue 24 item 5): through gyrocald on the sim station, each
failure named in its one line, and a pass on a good station after its soak; `start` refused
with the list, and accepted with --override, which is journalled with the checks it overrode;
and the same command without a daemon, which says the soak history is not available.

The clock: a test cannot change the machine's, so GYROCAL_TIME_SYNC_FILE names a file holding
what `timedatectl show -p NTPSynchronized` prints (the time source's test double).
The soak's history: seeded, as gyrocald writes it (environment/sim.history beside the journal,
one "UNIX_S TEMPERATURE_C HUMIDITY_PCT" line a minute), with the temperatures of the
simulator's laboratory model (config/sim.yaml: 20.0 degC + 0.05 degC/h + a 0.1 degC swing of
period 14400 s; an excursion is a trapezoid, sim/physics environment_model.cpp) worked out
here, for the 4 h 10 min before now. Seeding, not running the sim at speed: the history is kept
on the wall clock, which a test cannot hurry.

usage: preflight_test.py BUILD_DIR SOURCE_DIR"""

import math
import os
import re
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def lab_temperature(t, excursion_at=None, delta=2.0, ramp=60.0, hold=600.0):
    """The sim's laboratory at station time t (s), as suspenders_test.py works it out."""
    v = 20.0 + 0.05 * t / 3600.0 + 0.1 * math.sin(2.0 * math.pi * t / 14400.0)
    if excursion_at is not None:
        x = t - excursion_at
        if x > 0:
            up = min(1.0, x / ramp)
            after = x - ramp - hold
            down = 1.0 if after <= 0 else max(0.0, 1.0 - after / ramp)
            v += delta * min(up, down)
    return v


def seed_history(d, excursion_ago_s=None):
    """4 h 10 min of minutes ending now; an excursion `excursion_ago_s` before now."""
    folder = os.path.join(os.path.dirname(d.database), "environment")
    os.makedirs(folder, exist_ok=True)
    now = time.time()
    span = 4 * 3600 + 600
    lines = []
    for i in range(span // 60 + 1):
        age = span - 60 * i
        t = span - age  # the lab's own time, 0 at the history's start
        at = None if excursion_ago_s is None else span - excursion_ago_s
        lines.append(f"{now - age:.3f} {lab_temperature(t, at):.3f} 45.0\n")
    with open(os.path.join(folder, "sim.history"), "w") as f:
        f.writelines(lines)


def time_source(d, synchronised):
    path = os.path.join(d.dir, "ntp")
    with open(path, "w") as f:
        f.write(f"NTPSynchronized={'yes' if synchronised else 'no'}\n")
    os.environ["GYROCAL_TIME_SYNC_FILE"] = path


def preflight(d, *extra):
    r = d.cli("preflight", "sim", "clause7/full", *extra, check=False, timeout=120)
    lines = {}
    for line in r.stdout.splitlines():
        m = re.match(r"(ok|FAIL|n/a)\s+(\S+)\s+(.*)", line)
        if m:
            lines[m.group(2)] = (m.group(1), m.group(3))
    return r, lines


def failed(lines):
    return sorted(name for name, (outcome, _) in lines.items() if outcome == "FAIL")


def case(build, source, name, prepare, expect, station_extra="", **kw):
    d = Daemon(build, source, station_extra=station_extra, preflight=True, **kw)
    try:
        time_source(d, True)
        prepare(d)
        d.start()
        r, lines = preflight(d)
        expect(r, lines, d)
        print(f"{name}: {' | '.join(f'{o} {n}' for n, (o, _) in lines.items())}")
    finally:
        d.close()


def main():
    build, source = sys.argv[1], sys.argv[2]
    t0 = time.time()

    # ---- a good station after its soak: every check passes, exit 0 ----
    def good(r, lines, d):
        check(r.returncode == 0, f"preflight exited {r.returncode}: {r.stdout}{r.stderr}")
        check(set(lines) == {"end", "standards", "disk", "clock", "devices", "environment",
                             "soak"}, f"checks {sorted(lines)}")
        check(not failed(lines), f"failed {failed(lines)}: {r.stdout}")
        # The seeded minutes reach 4 h 10 min back; the first inside the soak's 4 h is at most
        # a minute after its start (the check runs seconds after the seeding).
        check(re.match(r"(3 h 59|4 h 00) min of history", lines["soak"][1]), lines["soak"][1])
        # The start is accepted without an override, and records none.
        session = d.start_session("clause7/full")
        overrides = d.events(session, "override")
        check(not overrides, f"override events {overrides}")
        # gyrocald keeps the history while the session runs (environment_sample_s: 1 here):
        # from the session's own readings, once it has read the laboratory past the prompt.
        d.cli("confirm", session)
        began = time.time()
        d.wait_for(session, lambda s: s["environment"] is not None, "a laboratory reading", 30)
        time.sleep(3.0)
        check(d.status(session)["state"] in ("running", "suspended"), "the session ended early")
        with open(os.path.join(os.path.dirname(d.database), "environment", "sim.history")) as f:
            during = [l for l in f if float(l.split()[0]) > began]
        check(len(during) >= 2, f"history lines while the session ran: {during}")
        d.cli("abort", session)
    case(build, source, "good", lambda d: seed_history(d), good, speed=20,
         extra_config="environment_sample_s: 1\n")

    # ---- an overdue standard: the turntable due before the planned end (today) ----
    def overdue(d):
        seed_history(d)
        path = os.path.join(d.stations, "sim.yaml")
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text.replace("due: 2030-06-30", "due: 2020-01-31", 1))

    def overdue_expect(r, lines, d):
        check(r.returncode == 1 and failed(lines) == ["standards"], f"{failed(lines)} {r.stdout}")
        check("turntable" in lines["standards"][1] and "2020-01-31" in lines["standards"][1],
              lines["standards"][1])
    case(build, source, "overdue standard", overdue, overdue_expect)

    # ---- a full disk: the journal on an 8 MiB tmpfs, the session needs ~90 MiB ----
    mounted = {}

    def full(d):
        mounted["at"] = d.journal_on_tmpfs("8m")
        seed_history(d)

    def full_expect(r, lines, d):
        if mounted["at"] is None:
            print("full disk: SKIP (cannot mount a tmpfs here)")
            return
        check(r.returncode == 1 and failed(lines) == ["disk"], f"{failed(lines)} {r.stdout}")
        # 249 readings x 4 KiB + 3 x 4 MiB, twice, + 64 MiB = 94 314 496 B = 89.9 MiB.
        # The tmpfs holds the new journal and the history too: 7.x or 8.0 MiB free.
        check("= 89.9 MiB" in lines["disk"][1] and
              re.search(r"has [78]\.\d MiB free", lines["disk"][1]), lines["disk"][1])
    case(build, source, "full disk", full, full_expect)

    # ---- an unsynchronised clock (the time source's double says no) ----
    d = Daemon(build, source, preflight=True)
    try:
        time_source(d, False)
        seed_history(d)
        d.start()
        r, lines = preflight(d)
        check(r.returncode == 1 and failed(lines) == ["clock"], f"{failed(lines)} {r.stdout}")
        check("not synchronised" in lines["clock"][1], lines["clock"][1])
        # start refuses with the list; --override runs it and journals what it overrode.
        args = ["start", "--station", "sim", "--procedure", "clause7/full", "--instrument-model",
                "FOG-1", "--instrument-serial", "SN42", "--operator", "alice"]
        refused = d.cli(*args, check=False)
        check(refused.returncode == 1 and "preflight failed: clock:" in refused.stderr,
              f"start without --override: {refused.returncode} {refused.stderr}")
        ok = d.cli(*args, "--override", "the NTP server is down tonight; checked by hand")
        session = ok.stdout.splitlines()[0].strip()
        overrides = [e["reason"] for e in d.events(session, "override")]
        check(len(overrides) == 1 and overrides[0].startswith("preflight: clock: ") and
              "overridden by alice: the NTP server is down" in overrides[0],
              f"override events {overrides}")
        d.cli("abort", session)
        print(f"unsynchronised clock: {lines['clock'][0]} clock; start refused, then overridden: "
              f"{overrides[0][:100]}")
    finally:
        d.close()

    # ---- a silent device: the gyro's link lost from the start (sim.faults.link_loss) ----
    def silent_expect(r, lines, d):
        check(r.returncode == 1 and "devices" in failed(lines), f"{failed(lines)} {r.stdout}")
        check("gyro" in lines["devices"][1], lines["devices"][1])
    case(build, source, "silent device", lambda d: seed_history(d), silent_expect,
         station_extra="  faults: { link_loss: [ { device: gyro, start_s: 0, "
                       "duration_s: 1000000 } ] }\n")

    # ---- the laboratory left (20 +- 1) degC 3 h before: the sim's excursion in the history ----
    def excursion_expect(r, lines, d):
        check(r.returncode == 1 and failed(lines) == ["soak"], f"{failed(lines)} {r.stdout}")
        # The excursion starts 3 h before now and ramps 2 degC in 60 s: the minute sample
        # after its start is the first outside the band, 2 h 59 min before now.
        check(re.search(r"left \(20 ± 1\) °C 2 h 59 min ago", lines["soak"][1]),
              lines["soak"][1])
    case(build, source, "excursion 3 h before", lambda d: seed_history(d, 3 * 3600),
         excursion_expect)

    # ---- no daemon: checked here, the soak history not available ----
    with tempfile.TemporaryDirectory() as out:
        os.environ["GYROCAL_TIME_SYNC_FILE"] = os.path.join(out, "ntp")
        with open(os.environ["GYROCAL_TIME_SYNC_FILE"], "w") as f:
            f.write("NTPSynchronized=yes\n")
        gyrocal = os.path.join(build, "daemon", "cli", "gyrocal")
        r = run([gyrocal, "--socket", os.path.join(out, "none.sock"), "preflight",
                 os.path.join(source, "config", "sim.yaml"),
                 os.path.join(source, "procedures", "clause7", "full.yaml"),
                 "--plugins", os.path.join(build, "plugins"), "--out", out], 120)
        check(r.returncode == 1 and "no daemon at" in r.stderr, f"{r.returncode} {r.stderr}")
        soak = [l for l in r.stdout.splitlines() if " soak " in f" {l} "]
        check(soak and soak[0].startswith("FAIL") and "no environment history here" in soak[0],
              f"local soak line {soak}: {r.stdout}")
        others = [l for l in r.stdout.splitlines() if l.startswith("FAIL") and l not in soak]
        check(not others, f"local failures besides the soak: {others}")
        print(f"no daemon: {soak[0][:90]}")
    print(f"preflight: ok in {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
