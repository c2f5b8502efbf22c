#!/usr/bin/python3
"""The short procedure on the real clock, decoupled (issues 10 and 16, "What it must show"):
tests/data/real-clock/short.yaml by `gyrocal run` against a separate gyrocal-sim with
sim.coupled_trigger: false and `trigger: host-trigger`, for one device combination
(tests/support/real_clock_station.py starts the simulator and fills the station template).

Checks the outcome, never the timing (that is tests/bench/bench_real_clock's): exit status 0,
three E readings at 30°, 60° and 90°, each table reading latched on its target and each
gyro reading close to it, and no flag at all.

usage: real_clock_test.py BUILD_DIR SOURCE_DIR TURNTABLE GYRO   (modbus|line, can|serial)"""

import csv
import os
import sys
import tempfile

build_dir, source_dir, turntable, gyro = sys.argv[1:5]
sys.path.insert(0, os.path.join(source_dir, "tests", "support"))
import real_clock_station as rc  # noqa: E402

TIME_SCALE = float(os.environ.get("GYROCAL_TEST_TIME_SCALE", "1"))

# Bounds from the simulator's truth (tests/data/real-clock/sim.yaml), not from a run:
#   table: the reported position at rest is within the in-position window (0.5″) of the
#     target, and the driver latches it where it rests: |S − point| ≤ 0.5″.
#   gyro: E = M − S sums the gyro's non-linearity (0.5″), its scale-factor error
#     (0.4 ppm × 90° = 0.13″), the table's positioning error (0.08″) and wobble (0.2″), the
#     A.4.2 tilt error for ψ = 0.1° (0.08″) and the bias over the run (0.005 °/h × 15 s =
#     0.02″): 1.01″ at worst, so |E| ≤ 1.5″ leaves room for noise (ARW 0.0005 °/√h over 1 s:
#     0.03″) and never hides a reading taken off its point (1° would be 3600″).
TABLE_BOUND_ARCSEC = 0.5
E_BOUND_ARCSEC = 1.5
POINTS = [30.0, 60.0, 90.0]


def fail(message, result=None):
    print(f"FAIL ({turntable}+{gyro}): {message}", file=sys.stderr)
    if result is not None:
        print(result.stderr, file=sys.stderr)
    sys.exit(1)


def main():
    paths = rc.Paths(build_dir, source_dir)
    combination = (turntable, gyro)
    if combination not in rc.COMBINATIONS:
        fail(f"no such combination; one of {rc.COMBINATIONS}")
    with tempfile.TemporaryDirectory(prefix="real-clock-test-") as work:
        # 12 s of station time; the bound is for a machine loaded many times over.
        r = rc.run_short(paths, combination, work, timeout_s=90 * TIME_SCALE)
        if r.returncode != 0:
            fail(f"gyrocal run: exit {r.returncode}", r)
        j = r.results
        if j["session"]["clock"] != "real":
            fail(f"session.clock is {j['session']['clock']}, not real")
        if j["session"]["readings"] != 3:
            fail(f"{j['session']['readings']} readings, not 3")
        if j["flags"]:
            fail("unexpected flags: " + "; ".join(f"{f['code']}: {f['message']}"
                                                  for f in j["flags"]), r)
        points = j["E"]["points"]
        if [p["point_deg"] for p in points] != POINTS:
            fail(f"E points {[p['point_deg'] for p in points]}, not {POINTS}")
        for p in points:
            if abs(p["E_arcsec"]) > E_BOUND_ARCSEC:
                fail(f"E at {p['point_deg']}° is {p['E_arcsec']}″, beyond {E_BOUND_ARCSEC}″")
        with open(os.path.join(work, "out", "raw.csv")) as f:
            rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
        if len(rows) != 3:
            fail(f"raw.csv has {len(rows)} readings, not 3")
        for row, point in zip(rows, POINTS):
            if row["item"] != "E" or float(row["point_deg"]) != point:
                fail(f"raw.csv reading {row} is not E at {point}°")
            table = float(row["table_deg"])
            if abs(table - point) * 3600.0 > TABLE_BOUND_ARCSEC:
                fail(f"table read {table}° at {point}°, beyond {TABLE_BOUND_ARCSEC}″")
    print(f"PASS ({turntable}+{gyro}): 3 readings, E "
          + ", ".join(f"{p['E_arcsec']:+.3f}″" for p in points))


if __name__ == "__main__":
    main()
