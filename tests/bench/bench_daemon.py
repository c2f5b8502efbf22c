#!/usr/bin/env python3
"""gyrocald's footprint: the real daemon (build/daemon/gyrocald/gyrocald) on a temporary
config with the embedded simulated station, as the daemon's integration tests start it
(tests/integration/daemon/daemon_harness.py).

Figures, measured in one run:
  idle   RSS after start-up (VmRSS, /proc/PID/status)              target <= 20 MB
         CPU with no session over --idle-seconds (default 60):
         (utime + stime) delta of /proc/PID/stat / elapsed,
         in % of one core                                         target <= 0.1 %
  growth RSS before, during and after each full clause 7 campaign (clause7/full.yaml,
         sim_speed 0: virtual time, as fast as the host can); the growth from the end of the
         first campaign to the end of the second                  target <= --tolerance-mb

The tolerance (default 1 MB) is allocator noise, not a budget for a leak: glibc's malloc keeps
freed chunks for reuse and trims the heap top only past M_TRIM_THRESHOLD (128 KiB), and a
session's thread gets an arena of its own whose freed pages need not go back to the system.
A second campaign identical to the first allocates the same sizes again, so it should reuse
what the first left behind; a leak of even one reading's worth per reading (249 readings) or
of a session object per campaign shows as steady growth from one campaign to the next, which
--campaigns N > 2 makes visible.

Generated into the build tree as tests/bench/bench_daemon (run it from there; the build and
source folders are filled in). Not a ctest test: a figure on a loaded machine is not a verdict.

usage: bench_daemon [--idle-seconds S] [--campaigns N] [--tolerance-mb MB]
                    [--build DIR] [--source DIR] [--keep]"""

import argparse
import os
import sys
import time

BUILD_DIR = "@PROJECT_BINARY_DIR@"
SOURCE_DIR = "@PROJECT_SOURCE_DIR@"

MB = 1024 * 1024  # VmRSS is in kB (KiB); "MB" in the targets means MiB here
RSS_TARGET_MB = 20.0
CPU_TARGET_PCT = 0.1


def verdict(ok):
    return "PASS" if ok else "FAIL"


def rss_bytes(pid):
    return status_kib(pid, "VmRSS") * 1024


def cpu_ticks(pid):
    """utime + stime of the whole process (every thread), in clock ticks."""
    with open(f"/proc/{pid}/stat") as f:
        text = f.read()
    # The command name is in parentheses and may hold spaces: split after its closing one.
    fields = text[text.rindex(")") + 2:].split()
    # Fields 14 and 15 of proc(5) are utime and stime; after the name, state is field 3.
    return int(fields[14 - 3]) + int(fields[15 - 3])


def run_ns(pid):
    """Time on CPU of every thread, in ns (/proc/PID/task/*/schedstat); None if unavailable."""
    total = 0
    try:
        for tid in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{tid}/schedstat") as f:
                total += int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None
    return total


def pss_kib(pid):
    """Proportional set size (shared library pages divided among their users), in KiB."""
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                if line.startswith("Pss:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return "?"


def threads(pid):
    return len(os.listdir(f"/proc/{pid}/task"))


def mb(b):
    return b / MB


def campaign(d, n):
    """One full clause 7 campaign; returns the RSS samples (before, max during, after)."""
    pid = d.proc.pid
    before = rss_bytes(pid)
    t0 = time.monotonic()
    session = d.start_session("clause7/full", operator="bench")
    peak = before
    samples = 0
    confirmed = 0
    deadline = t0 + 900
    while True:
        d.check_alive(f"campaign {n}")
        peak = max(peak, rss_bytes(pid))
        samples += 1
        s = d.status(session)
        if s["state"] == "finished":
            break
        if s["state"] in ("aborted", "broken"):
            raise AssertionError(f"campaign {n}: session {s['state']}: {s['reason']}")
        if s["prompt"]:  # "Mount the instrument" before run 1
            d.cli("confirm", session, "--operator", "bench")
            confirmed += 1
        if time.monotonic() > deadline:
            raise AssertionError(f"campaign {n} did not finish: {s}")
        time.sleep(0.05)
    wall = time.monotonic() - t0
    peak = max(peak, rss_bytes(pid))
    # The server reaps an ended session on its next tick (every 0.5 s): let it, then let the
    # session's thread go, before the "after" figure.
    time.sleep(1.5)
    d.check_alive(f"the end of campaign {n}")
    after = rss_bytes(pid)
    readings = len(d.readings(session))
    print(f"campaign {n}: session {session}, {readings} readings, {confirmed} prompt(s) "
          f"confirmed, {wall:.1f} s wall; RSS before {mb(before):.2f} MB, during max "
          f"{mb(peak):.2f} MB ({samples} samples), after {mb(after):.2f} MB; "
          f"{threads(pid)} threads after")
    return before, peak, after


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--idle-seconds", type=float, default=60.0,
                    help="how long to measure idle CPU (default 60; 5 for a quick run)")
    ap.add_argument("--campaigns", type=int, default=2,
                    help="full campaigns to run (default 2; at least 2 for the growth figure)")
    ap.add_argument("--tolerance-mb", type=float, default=1.0,
                    help="allowed RSS growth from the end of campaign 1 to the end of the last "
                         "(default 1 MB: allocator noise)")
    ap.add_argument("--build", default=BUILD_DIR)
    ap.add_argument("--source", default=SOURCE_DIR)
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = ap.parse_args()
    if args.campaigns < 2:
        ap.error("--campaigns must be at least 2")

    sys.path.insert(0, os.path.join(args.source, "tests", "integration", "daemon"))
    global status_kib  # the helpers above use it too
    from daemon_harness import Daemon, status_kib  # noqa: E402

    d = Daemon(args.build, args.source, speed=0.0)
    failed = False
    try:
        d.start()
        pid = d.proc.pid
        # Start-up is done once the socket answers (Daemon.start); give the stations' probe
        # connections a moment to be torn down before the first figure.
        time.sleep(1.0)
        idle_rss = rss_bytes(pid)
        print(f"gyrocald pid {pid}: {d.gyrocald()}")
        print(f"  VmRSS {status_kib(pid, 'VmRSS')} kB = RssAnon {status_kib(pid, 'RssAnon')} + "
              f"RssFile {status_kib(pid, 'RssFile')} + RssShmem {status_kib(pid, 'RssShmem')} kB;"
              f" VmHWM {status_kib(pid, 'VmHWM')} kB; Pss {pss_kib(pid)} kB; "
              f"{threads(pid)} threads")
        ok = mb(idle_rss) <= RSS_TARGET_MB
        failed |= not ok
        print(f"idle RSS after start-up: {mb(idle_rss):.2f} MB (target <= {RSS_TARGET_MB:g} MB) "
              f"{verdict(ok)}")

        hz = os.sysconf("SC_CLK_TCK")
        t0, c0, n0 = time.monotonic(), cpu_ticks(pid), run_ns(pid)
        time.sleep(args.idle_seconds)
        d.check_alive("the idle period")
        t1, c1, n1 = time.monotonic(), cpu_ticks(pid), run_ns(pid)
        elapsed = t1 - t0
        pct = (c1 - c0) / hz / elapsed * 100.0
        resolution = 1.0 / hz / elapsed * 100.0
        ok = pct <= CPU_TARGET_PCT
        failed |= not ok
        print(f"idle CPU over {elapsed:.1f} s: {pct:.3f} % of one core ({c1 - c0} ticks of "
              f"1/{hz} s; resolution {resolution:.3f} %) (target <= {CPU_TARGET_PCT:g} %) "
              f"{verdict(ok)}")
        if resolution > CPU_TARGET_PCT:
            print(f"  note: {elapsed:.0f} s resolves only {resolution:.2f} %, coarser than the "
                  f"target; one tick fails it. Take the figure from a 60 s run.")
        if n0 is not None and n1 is not None:
            print(f"  cross-check, schedstat run time of every thread: "
                  f"{(n1 - n0) / 1e9 / elapsed * 100.0:.4f} % of one core")
        idle_after = rss_bytes(pid)
        print(f"  RSS after the idle period: {mb(idle_after):.2f} MB")

        ends = []
        for n in range(1, args.campaigns + 1):
            _, _, after = campaign(d, n)
            ends.append(after)
        growth = ends[-1] - ends[0]
        ok = mb(growth) <= args.tolerance_mb
        failed |= not ok
        between = ", ".join(f"{mb(b - a):+.2f}" for a, b in zip(ends, ends[1:]))
        print(f"RSS growth from the end of campaign 1 to the end of campaign {len(ends)}: "
              f"{mb(growth):+.2f} MB ({growth // 1024:+d} kB; per campaign {between} MB) "
              f"(target <= {args.tolerance_mb:g} MB, allocator noise) {verdict(ok)}")
        # Measured with smaps: about half is cairo, freetype, fontconfig and the DejaVu fonts
        # paged in by the first certificate, the rest the heap and an anonymous arena.
        print(f"RSS growth from idle to the end of campaign 1: {mb(ends[0] - idle_after):+.2f} MB "
              f"(the first certificate pages in cairo, fontconfig and the fonts: not a verdict)")
        code = d.term()
        print(f"gyrocald stopped on SIGTERM, exit {code}")
    finally:
        if args.keep:
            d.keep()
        else:
            d.close()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
