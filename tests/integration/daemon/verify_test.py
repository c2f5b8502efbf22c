"""`gyrocal verify` against a real daemon and journal (issue 12, ISO/IEC 17025 7.5): a session run
to the end verifies intact, by the daemon and offline from the SQLite file (--journal); after a
reading is changed behind the journal's back with sqlite3, both name that reading as altered and
exit 1, and intact again once it is changed back; after a reading of another session is deleted,
both name the gap at the row after it.

A chain that cannot be cut (issue 30 item 1): in a copy of the journal per chained table the
session has rows of, a row is deleted and its tombstone made up as a forger would (its seq and
hash written into chain_discarded, no hash computed); offline verify names that row, its table
and its seq, as removed. The same forgery on the daemon's own journal is named by the daemon.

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


# The chained tables and how a forger picks a row of the session in each (the first after link 1,
# so the rows after it are still there); a table the session has no row in is skipped.
CHAINED = ("events", "readings", "runs", "flags", "device_stats", "issued_certificates")


def forge_tombstone(database, session, table):
    """Deletes the session's first row of `table` after link 1 and writes its tombstone as the
    issue describes the forgery: its seq and hash, no hash of the tombstone's own computed.
    Returns (rowid, seq), or None when the session has no such row."""
    db = sqlite3.connect(database)
    try:
        row = db.execute(f"SELECT rowid, chain_seq, chain_hash FROM {table} WHERE session_id = ? "
                         "AND chain_seq > 1 ORDER BY chain_seq LIMIT 1", (session,)).fetchone()
        if row is None:
            return None
        rowid, seq, chain_hash = row
        db.execute(f"DELETE FROM {table} WHERE rowid = ?", (rowid,))
        db.execute("INSERT INTO chain_discarded (session_id, table_name, row_id, discarded_seq, "
                   "discarded_hash, reason, discarded_at, chain_seq, chain_hash) VALUES "
                   "(?, ?, ?, ?, ?, 'run redone on resume', '2026-01-01T00:00:00.000Z', ?, ?)",
                   (session, table, rowid, seq, chain_hash, seq, chain_hash))
        db.commit()
    finally:
        db.close()
    return rowid, seq


def cut_with_made_up_tombstones(d, session):
    folder = os.path.join(d.dir, "forged")
    os.makedirs(folder, exist_ok=True)
    cut = []
    for table in CHAINED:
        copy = os.path.join(folder, f"{table}.sqlite")
        source = sqlite3.connect(d.database)
        target = sqlite3.connect(copy)
        try:
            source.backup(target)  # a consistent copy of the WAL journal
        finally:
            target.close()
            source.close()
        forged = forge_tombstone(copy, session, table)
        if forged is None:
            continue
        rowid, seq = forged
        expected = f"{table} row {rowid} (chain {seq}): removed: it was deleted, and "
        r = run([d.gyrocal(), "verify", "--journal", copy, session], 60)
        check(r.returncode == 1 and r.stdout.startswith(expected),
              f"offline verify after {table} row {rowid} was cut: exit {r.returncode}, "
              f"{r.stdout!r}{r.stderr}, expected {expected!r}")
        cut.append(table)
    # A K session has events, readings, committed runs and device statistics at least.
    for table in ("events", "readings", "runs", "device_stats"):
        check(table in cut, f"no {table} row to cut in session {session}: cut {cut}")
    # And through the daemon, on its own journal.
    rowid, seq = forge_tombstone(d.database, session, "events")
    expected = f"events row {rowid} (chain {seq}): removed: it was deleted, and "
    r = d.cli("verify", session, check=False)
    check(r.returncode == 1 and r.stdout.startswith(expected),
          f"verify after events row {rowid} was cut: exit {r.returncode}, {r.stdout!r}, "
          f"expected {expected!r}")
    body = json.loads(d.cli("verify", session, "--json", check=False).stdout)
    check(body["intact"] is False and body["first_bad"]["table"] == "events" and
          body["first_bad"]["chain_seq"] == seq and body["first_bad"]["problem"] == "removed",
          f"verify --json after the cut: {body}")
    print(f"verify: cut rows of {', '.join(cut)} named")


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
        # Issue 30 item 2: signed, by the key the daemon made beside the journal at its start.
        m = re.fullmatch(rf"journal chain of session {re.escape(session)}: (\d+) rows, intact; "
                         r"signed \(\d+ heads\) by SHA256:([0-9a-f]{8} ){7}[0-9a-f]{8}, as "
                         r"recorded in the journal\n", r.stdout)
        check(m is not None, f"verify printed {r.stdout!r}")
        key = os.path.join(d.dir, "station-key.pem")
        shown = run([d.gyrocal(), "key", "show", key], 60)
        check(shown.returncode == 0 and shown.stdout.strip() in r.stdout,
              f"key show: {shown.stdout!r}{shown.stderr} not in {r.stdout!r}")
        check(oct(os.stat(key).st_mode & 0o777) == "0o600", "the key is not 0600")
        r = run([d.gyrocal(), "verify", "--journal", d.database, session, "--public-key",
                 key + ".pub"], 60)
        check(r.returncode == 0 and r.stdout.endswith(", the key given\n"),
              f"verify --public-key: exit {r.returncode}, {r.stdout!r}{r.stderr}")
        check(int(m.group(1)) >= READINGS + RUNS, f"only {m.group(1)} links")
        r = run([d.gyrocal(), "verify", "--journal", d.database, session], 60)
        check(r.returncode == 0 and r.stdout == m.group(0),
              f"offline verify: exit {r.returncode}, {r.stdout!r}{r.stderr}")

        db = sqlite3.connect(d.database)
        try:
            rowid, seq, gyro_deg = db.execute(
                "SELECT id, chain_seq, gyro_deg FROM readings WHERE session_id = ? "
                "AND reading_index = 2", (session,)).fetchone()
        finally:
            db.close()
        check(gyro_deg != 359.5, f"reading 2 already reads {gyro_deg}")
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
        restored = "NULL" if gyro_deg is None else repr(gyro_deg)
        sql(d.database, f"UPDATE readings SET gyro_deg = {restored} WHERE id = {rowid}")
        r = d.cli("verify", session, check=False)
        check(r.returncode == 0 and r.stdout == m.group(0),
              f"verify after the value is restored: exit {r.returncode}, {r.stdout!r}")
        cut_with_made_up_tombstones(d, session)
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
        # A key others may read stops the start, naming the chmod (issue 30 item 2).
        d.term()
        os.chmod(key, 0o644)
        r = run([d.gyrocald(), "--config", d.config], 60)
        check(r.returncode == 2 and f"run: chmod 600 {key}" in r.stderr,
              f"gyrocald with a 0644 key: exit {r.returncode}, {r.stderr!r}")
        print("verify: ok")
    finally:
        d.close()


if __name__ == "__main__":
    main()
