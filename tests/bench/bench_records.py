#!/usr/bin/python3
"""The laboratory's registers at scale (issue 26 item 4; docs/records.md "Scale").

Ten stations' worth of archive, 10 x 500 sessions of 249 readings, loaded into a scratch
PostgreSQL (tests/integration/archive/pg_harness.py) through the archive's own migrations, then
every register asked many times through the registers library (bench_records_queries: p50, p99
and max per register; target p99 <= 100 ms). The rows are generated in the server with
generate_series from one template session, not by running 5,000 sessions: the registers read
sessions, results, issued_certificates and standards, whose shapes the template keeps (a
result value with K, E and R among ~30 KB of other fields, a 4 KiB PDF that does not compress,
three standards a session), and the 1,245,000 readings make the tables the size a laboratory's
are. Serials: 200 instruments, each calibrated about 25 times across the stations; every 25th
certificate corrected once; the environment sensor of station i is shared with station i+5.

Then the archiver's lag behind a committing station (target p99 <= 2 s): a gyrocald on the
simulated station runs clause7/full into the loaded archive through gyrocal-archive (archiver_lag).

usage: bench_records [--runs N] [--stations N] [--sessions N] [--lag-speed X]
"""

import argparse
import os
import subprocess
import sys
import time

BUILD_DIR = "@PROJECT_BINARY_DIR@"
SOURCE_DIR = "@PROJECT_SOURCE_DIR@"
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "integration", "archive"))
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "integration", "records"))
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "integration", "daemon"))
from daemon_harness import Daemon  # noqa: E402
from pg_harness import PG_BIN, ScratchPostgres, pg_available  # noqa: E402
from records_fixture import READINGS, SERIALS, load_sql  # noqa: E402


def psql_script(pg, sql, timeout=1800):
    r = subprocess.run([os.path.join(PG_BIN, "psql"), "-X", "-q", "-v", "ON_ERROR_STOP=1",
                        "-d", pg.uri()], input=sql, capture_output=True, text=True,
                       timeout=timeout)
    if r.returncode != 0:
        raise SystemExit(f"psql exited {r.returncode}: {r.stderr[-2000:]}")


def archiver_lag(pg, speed):
    """The archiver's lag behind a committing station: one gyrocald on the simulated station
    runs clause7/full at `speed` while gyrocal-archive follows its journal into the loaded
    archive; a reading's lag is the commit time of the PostgreSQL transaction that copied it
    (track_commit_timestamp) minus its host_time in the journal (the station's clock at its
    commit, to the millisecond; the same machine's clock)."""
    pg.psql("ALTER SYSTEM SET track_commit_timestamp = on")
    pg.restart()
    d = Daemon(BUILD_DIR, SOURCE_DIR, speed=speed)
    path = os.path.join(d.stations, "sim.yaml")
    text = open(path).read()
    head = "station:\n  name: gyrocal simulated station\n"
    with open(path, "w") as f:
        f.write(text.replace(head, head + "  id: bench-live\n", 1))
    config = os.path.join(d.dir, "archive.yaml")
    with open(config, "w") as f:
        f.write(f'database: "{pg.uri()}"\npoll_ms: 200\njournals:\n'
                f"  - {{ path: {d.database}, station: bench-live }}\n")
    archiver = subprocess.Popen([os.path.join(BUILD_DIR, "archive", "gyrocal-archive"),
                                 "--config", config], stderr=subprocess.DEVNULL)
    try:
        d.start()
        session = d.start_session("clause7/full")
        deadline = time.monotonic() + 600
        while d.status(session)["state"] != "finished":
            if d.status(session)["prompt"]:
                d.cli("confirm", session, "--operator", "alice", check=False)
            if time.monotonic() > deadline:
                raise SystemExit("bench_records: the campaign did not finish in 600 s")
            time.sleep(0.2)
        while int(pg.scalar("SELECT count(*) FROM readings WHERE station_id = 'bench-live'")) \
                < READINGS and time.monotonic() < deadline:
            time.sleep(0.2)
        row = pg.psql(
            "SELECT count(*), percentile_cont(ARRAY[0.5, 0.99]) WITHIN GROUP (ORDER BY lag),"
            " max(lag) FROM (SELECT extract(epoch FROM pg_xact_commit_timestamp(xmin)"
            " - host_time::timestamptz) AS lag FROM readings"
            " WHERE station_id = 'bench-live') AS l")[0]
        n, quantiles, worst = int(row[0]), row[1].strip("{}").split(","), float(row[2])
        p50, p99 = float(quantiles[0]), float(quantiles[1])
        print(f"archiver lag over {n} readings of clause7/full at {speed:g}x: p50 {p50:.3f} s, "
              f"p99 {p99:.3f} s, max {worst:.3f} s (target p99 <= 2 s): "
              f"{'met' if p99 <= 2.0 else 'NOT MET'}")
        return p99 <= 2.0
    finally:
        archiver.terminate()
        archiver.wait(timeout=30)
        d.close()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=300)
    p.add_argument("--stations", type=int, default=10)
    p.add_argument("--sessions", type=int, default=500)
    p.add_argument("--lag-speed", type=float, default=1500.0,
                   help="the live station's sim_speed for the archiver's lag (0: no lag run)")
    a = p.parse_args()
    why = pg_available()
    if why:
        raise SystemExit(f"bench_records: {why}")
    with ScratchPostgres() as pg:
        pg.migrate(BUILD_DIR)
        t0 = time.monotonic()
        psql_script(pg, load_sql(a.stations, a.sessions))
        loaded = time.monotonic() - t0
        counts = {t: pg.scalar(f"SELECT count(*) FROM {t}")
                  for t in ("sessions", "readings", "issued_certificates", "standards")}
        size = pg.scalar("SELECT pg_size_pretty(pg_database_size(current_database()))")
        print(f"loaded in {loaded:.1f} s: " + ", ".join(f"{v} {k}" for k, v in counts.items()) +
              f"; database {size}")
        serials = ",".join(f"SN-{i:04d}" for i in range(0, SERIALS, 7))
        standards = ",".join([f"TT-{s:02d}" for s in range(a.stations)] +
                             [f"ENV-{s:02d}" for s in range(min(5, a.stations))])
        total = a.stations * a.sessions
        numbers = ",".join(f"GC-2026-{g + 1:05d}" for g in range(0, total, max(1, total // 50)))
        r = subprocess.run([os.path.join(BUILD_DIR, "tests", "bench", "bench_records_queries"),
                            pg.uri(), str(a.runs), serials, standards, numbers], timeout=1800)
        lag_ok = archiver_lag(pg, a.lag_speed) if a.lag_speed > 0 else True
        return r.returncode if r.returncode != 0 else (0 if lag_ok else 1)


if __name__ == "__main__":
    sys.exit(main())
