#!/usr/bin/env python3
"""The short procedure on the real clock (issues 10 and 16, "What it must show"):
tests/data/real-clock/short.yaml (three moves, three readings) run by `gyrocal run` against a
separate gyrocal-sim, decoupled (sim.coupled_trigger: false), with `trigger: host-trigger`,
for each device combination:

  modbus+can      Modbus TCP turntable + CAN gyro (unix carrier)
  modbus+serial   Modbus TCP turntable + serial gyro (pty)
  line+can        serial (line protocol) turntable + CAN gyro
  line+serial     serial turntable + serial gyro

Figures, per run and combination (a fresh simulator each run):
  wall      the wall time of the whole `gyrocal run` process: start-up, plugins, connects,
            the run, the analysis and the outputs (certificate included)
  estimate  the dry run's station time, `gyrocal validate --json`'s estimated_duration_s
  ratio     wall / estimate                                        target <= 1.05
  station   the runner's station time as results.json records it (session.station_time_s),
            and its ratio to the estimate: what the runner itself adds

Generated into the build tree as tests/bench/bench_real_clock (run it from there; the build
and source folders are filled in). Not a ctest test: a figure on a loaded machine is not a
verdict; tests/integration/station/real_clock_test.py runs the same procedure and checks its
results without timing them.

usage: bench_real_clock [--runs N] [--only T+G ...] [--build DIR] [--source DIR]"""

import argparse
import os
import sys
import tempfile

BUILD_DIR = "@PROJECT_BINARY_DIR@"
SOURCE_DIR = "@PROJECT_SOURCE_DIR@"
TARGET = 1.05


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1, help="runs of each combination (1)")
    ap.add_argument("--only", action="append", default=[],
                    help="a combination, e.g. modbus+can (repeatable; default all four)")
    ap.add_argument("--build", default=BUILD_DIR)
    ap.add_argument("--source", default=SOURCE_DIR)
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(args.source, "tests", "support"))
    import real_clock_station as rc

    paths = rc.Paths(args.build, args.source)
    combinations = [c for c in rc.COMBINATIONS if not args.only or "+".join(c) in args.only]
    if not combinations:
        ap.error("no such combination: " + ", ".join(args.only))
    worst = 0.0
    failed = False
    for run in range(1, args.runs + 1):
        for c in combinations:
            with tempfile.TemporaryDirectory(prefix="bench-real-clock-") as work:
                r = rc.run_short(paths, c, work)
            name = "+".join(c)
            if r.returncode != 0:
                failed = True
                print(f"run {run} {name:13s} FAIL: gyrocal run exit {r.returncode}\n{r.stderr}",
                      flush=True)
                continue
            station = r.results["session"]["station_time_s"]
            ratio = r.wall_s / r.estimate_s
            worst = max(worst, ratio)
            print(f"run {run} {name:13s} wall {r.wall_s:7.3f} s  estimate {r.estimate_s:6.1f} s  "
                  f"ratio {ratio:.4f}  (station {station:7.3f} s, {station / r.estimate_s:.4f})"
                  f"  {rc.describe(c)}", flush=True)
    print(f"worst ratio {worst:.4f} (target <= {TARGET}): "
          f"{'PASS' if worst <= TARGET and not failed else 'FAIL'}")
    return 1 if failed or worst > TARGET else 0


if __name__ == "__main__":
    sys.exit(main())
