"""`gyrocal verify` against a real daemon and journal (issue 12, ISO/IEC 17025 7.5): a session run
to the end verifies intact, by the daemon and offline from the SQLite file (--journal); after a
reading is changed behind the journal's back with sqlite3, both name that reading as altered and
exit 1; after a reading of another session is deleted, both name the gap at the row after it.

The session's link count is worked out from the procedure, not read back: clause7/k-scale-factor
is 6 runs of one reading each (see cli_flow_test.py), so at least 6 readings and 6 committed runs
are chained, besides the events and device statistics.

usage: verify_test.py BUILD_DIR SOURCE_DIR"""

import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402

K_SCALE = "clause7/k-scale-factor"
READINGS = 6
RUNS = 6


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def sql(database, statement):
    """As an auditor would: the sqlite3 shell if there is one, else Python's module."""
    if shutil.which("sqlite3"):
        subprocess.run(["sqlite3", database, statement], check=True, timeout=30)
        return
    db = sqlite3.connect(database)
    try:
        db.execute(statement)
        db.commit()
    finally:
        db.close()


def main():
    build, source = sys.argv[1], sys.argv[2]
    d = Daemon(build, source, station_extra="  run_scoped: true\n", speed=1500)
    try:
        d.start()
        session = d.start_session(K_SCALE)
        r = d.cli("watch", session, timeout=120)
        check(r.returncode == 0, f"watch exited {r.returncode}")

        r = d.cli("verify", session, check=False)
        check(r.returncode == 0, f"verify of an untouched session exited {r.returncode}: "
              f"{r.stdout}{r.stderr}")
        m = re.fullmatch(rf"journal chain of session {re.escape(session)}: (\d+) rows, intact\n",
                         r.stdout)
        check(m is not None, f"verify printed {r.stdout!r}")
        check(int(m.group(1)) >= READINGS + RUNS, f"only {m.group(1)} links")
        r = run([d.gyrocal(), "verify", "--journal", d.database, session], 60)
        check(r.returncode == 0 and r.stdout == m.group(0),
              f"offline verify: exit {r.returncode}, {r.stdout!r}{r.stderr}")

        db = sqlite3.connect(d.database)
        try:
            rowid, seq = db.execute("SELECT id, chain_seq FROM readings WHERE session_id = ? "
                                    "AND reading_index = 2", (session,)).fetchone()
        finally:
            db.close()
        sql(d.database, f"UPDATE readings SET gyro_deg = 359.5 WHERE id = {rowid}")
        expected = f"readings row {rowid} (chain {seq}): altered: "
        r = d.cli("verify", session, check=False)
        check(r.returncode == 1, f"verify after the UPDATE exited {r.returncode}: {r.stdout}")
        check(r.stdout.startswith(expected), f"verify printed {r.stdout!r}, expected {expected}")
        r = d.cli("verify", session, "--json", check=False)  # exit 1 too
        body = json.loads(r.stdout)
        check(body["intact"] is False and body["first_bad"]["table"] == "readings" and
              body["first_bad"]["rowid"] == rowid and body["first_bad"]["problem"] == "altered",
              f"verify --json: {body}")
        r = run([d.gyrocal(), "verify", "--journal", d.database, session], 60)
        check(r.returncode == 1 and r.stdout.startswith(expected),
              f"offline verify after the UPDATE: exit {r.returncode}, {r.stdout!r}{r.stderr}")
        # A deleted row: a second session, one of its readings removed with sqlite3. The chain
        # has a gap where it was, named at the row after it.
        second = d.start_session(K_SCALE)
        d.cli("watch", second, timeout=120)
        db = sqlite3.connect(d.database)
        try:
            rowid, seq = db.execute("SELECT id, chain_seq FROM readings WHERE session_id = ? "
                                    "AND reading_index = 3", (second,)).fetchone()
        finally:
            db.close()
        sql(d.database, f"DELETE FROM readings WHERE id = {rowid}")
        expected = f"(chain {seq + 1}): removed: chain {seq} before it is missing"
        for r in (d.cli("verify", second, check=False),
                  run([d.gyrocal(), "verify", "--journal", d.database, second], 60)):
            check(r.returncode == 1 and expected in r.stdout,
                  f"verify after the DELETE: exit {r.returncode}, {r.stdout!r}, expected "
                  f"{expected!r}")
        r = d.cli("verify", "nobody", check=False)
        check(r.returncode == 1 and "nobody" in r.stderr, f"unknown session: {r.returncode}")
        print("verify: ok")
    finally:
        d.close()


if __name__ == "__main__":
    main()
