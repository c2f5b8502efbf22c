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

usage: bench_records [--runs N] [--stations N] [--sessions N]
"""

import argparse
import glob
import os
import subprocess
import sys
import time

BUILD_DIR = "@PROJECT_BINARY_DIR@"
SOURCE_DIR = "@PROJECT_SOURCE_DIR@"
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "integration", "archive"))
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "integration", "records"))
from pg_harness import PG_BIN, ScratchPostgres, pg_available  # noqa: E402
from records_fixture import SERIALS, load_sql  # noqa: E402


def psql_script(pg, sql, timeout=1800):
    r = subprocess.run([os.path.join(PG_BIN, "psql"), "-X", "-q", "-v", "ON_ERROR_STOP=1",
                        "-d", pg.uri()], input=sql, capture_output=True, text=True,
                       timeout=timeout)
    if r.returncode != 0:
        raise SystemExit(f"psql exited {r.returncode}: {r.stderr[-2000:]}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=300)
    p.add_argument("--stations", type=int, default=10)
    p.add_argument("--sessions", type=int, default=500)
    a = p.parse_args()
    why = pg_available()
    if why:
        raise SystemExit(f"bench_records: {why}")
    with ScratchPostgres() as pg:
        for f in sorted(glob.glob(os.path.join(SOURCE_DIR, "archive", "migrations", "*.sql"))):
            psql_script(pg, open(f).read())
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
        return r.returncode


if __name__ == "__main__":
    sys.exit(main())
