"""gyrocal-archive against a real PostgreSQL server (issue 26 item 1, "What it must show"): a scratch
server this test starts itself (pg_harness.py), two gyrocald daemons on the simulated station, a
clause 7 campaign each (clause7/full, 249 readings, at 1500x in virtual time), archived by one
gyrocal-archive that is killed with SIGKILL 20 times at random moments during the campaigns while
PostgreSQL is restarted twice under it. Then:

- every reading is in PostgreSQL exactly once, compared row by row and column by column with the
  journals (read with sqlite3), and so is every row of every other chained table (counts);
- the issued certificates' PDF and DCC are byte-identical to the journals';
- both sessions' standards name the turntable they share (SIM-T-0001), each under its station;
- `gyrocal-archive --verify` finds both chains intact; after one reading is altered in
  PostgreSQL it names that reading (session, table, row, chain) and exits 1;
- the archiver's log says when it lost the database and when it reconnected;
- the archiver's lag behind a committing station (the issue) is at most 2 s.

The figures are worked out from the journals (the reference), never from the archive's output.

usage: archive_test.py BUILD_DIR SOURCE_DIR [KILLS]"""

import glob
import hashlib
import json
import os
import random
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
from daemon_harness import Daemon, run, scaled  # noqa: E402
from pg_harness import ScratchPostgres, pg_available  # noqa: E402

PROCEDURE = "clause7/full"
READINGS = 249  # clause7/full's readings (gyrocal validate; kill_test.py)
STATIONS = ("bay-a", "bay-b")
READING_COLUMNS = ("id, session_id, run_key, reading_index, trigger_id, station_time_s, "
                   "host_time, item, repeat, rate_deg_s, pointing, point_deg, t_s, table_deg, "
                   "gyro_counts, gyro_deg, temperature_c, humidity_pct, flags, chain_seq, "
                   "chain_hash")
CHAINED = ("events", "readings", "flags", "device_stats", "issued_certificates",
           "chain_discarded", "static_chunks")


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def journal_rows(path, sql, args=()):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return db.execute(sql, args).fetchall()
    finally:
        db.close()


class ArchiverProcess:
    def __init__(self, build, config, logfile):
        self.exe = os.path.join(build, "archive", "gyrocal-archive")
        self.config = config
        self.log = open(logfile, "ab")
        self.logfile = logfile
        self.proc = None

    def start(self):
        self.proc = subprocess.Popen([self.exe, "--config", self.config], stdout=self.log,
                                     stderr=self.log)

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=scaled(10))

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            code = self.proc.wait(timeout=scaled(20))
            check(code == 0, f"gyrocal-archive exited {code} on SIGTERM")

    def text(self):
        self.log.flush()
        with open(self.logfile, errors="replace") as f:
            return f.read()

    def cli(self, *args):
        return run([self.exe, "--config", self.config, *args], 120)


def make_daemon(build, source, station_id):
    lab = os.path.join(source, "config", "laboratory.yaml")
    d = Daemon(build, source, speed=1500, extra_config=f"laboratory: {lab}\n")
    path = os.path.join(d.stations, "sim.yaml")
    with open(path) as f:
        text = f.read()
    head = "station:\n  name: gyrocal simulated station\n"
    check(head in text, "config/sim.yaml's station: section moved")
    with open(path, "w") as f:
        f.write(text.replace(head, head + f"  id: {station_id}\n", 1))
    return d


def confirm_prompts(d, session):
    s = d.status(session)
    if s["prompt"]:
        d.cli("confirm", session, "--operator", "alice", check=False)
    return s["state"]


def caught_up(pg, daemons, sessions):
    """Whether PostgreSQL holds every session up to its journal's head and every issue."""
    for station, d, session in zip(STATIONS, daemons, sessions):
        head = journal_rows(d.database, "SELECT chain_head_seq FROM sessions WHERE id = ?",
                            (session,))[0][0]
        got = pg.scalar(f"SELECT archived_seq FROM sessions WHERE station_id = '{station}' AND "
                        f"id = '{session}'")
        if got is None or int(got) != head:
            return False
    return True


def compare_readings(pg, station, database, session):
    want = journal_rows(database, f"SELECT {READING_COLUMNS} FROM readings WHERE session_id = ? "
                                  "ORDER BY chain_seq", (session,))
    text = pg.scalar(f"SELECT json_agg(json_build_array({READING_COLUMNS}) ORDER BY chain_seq) "
                     f"FROM readings WHERE station_id = '{station}' AND session_id = '{session}'")
    got = [tuple(r) for r in json.loads(text or "[]")]
    check(len(want) == READINGS, f"{station}: the journal holds {len(want)} readings, "
                                 f"not {READINGS}")
    check(len(got) == len(want), f"{station}: PostgreSQL holds {len(got)} readings of "
                                 f"session {session}, the journal {len(want)}")
    for w, g in zip(want, got):
        # == on numbers: the journal's INTEGER gyro_counts against PostgreSQL's double.
        check(w == g, f"{station}: reading differs:\n journal  {w}\n postgres {g}")
    distinct = pg.scalar(f"SELECT count(DISTINCT reading_index) FROM readings WHERE station_id = "
                         f"'{station}' AND session_id = '{session}'")
    check(int(distinct) == READINGS, f"{station}: {distinct} distinct reading indices")


def main():
    build, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    kills = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    why = pg_available()
    if why:
        print(f"SKIP: {why}")
        return 77
    seed = int(os.environ.get("GYROCAL_ARCHIVE_SEED", "20261224"))
    rng = random.Random(seed)
    print(f"kill moments drawn with seed {seed}")
    work = tempfile.mkdtemp(prefix="archive-test-")
    pg = ScratchPostgres()
    daemons = [make_daemon(build, source, s) for s in STATIONS]
    archiver = None
    try:
        pg.start()
        config = os.path.join(work, "archive.yaml")
        with open(config, "w") as f:
            f.write(f'database: "{pg.uri()}"\npoll_ms: 200\njournals:\n')
            for station, d in zip(STATIONS, daemons):
                f.write(f"  - {{ path: {d.database}, station: {station} }}\n")
        archiver = ArchiverProcess(build, config, os.path.join(work, "archive.log"))

        r = archiver.cli("migrate")
        check(r.returncode == 0 and "applied migration 1" in r.stdout,
              f"migrate: {r.returncode} {r.stdout}{r.stderr}")
        r = archiver.cli("migrate")
        check(r.returncode == 0 and "applied" not in r.stdout, f"second migrate: {r.stdout}")
        # Every migration once (archive/migrations: the archive's and the registers' 100).
        migrations = len(glob.glob(os.path.join(source, "archive", "migrations", "*.sql")))
        check(pg.scalar("SELECT count(*) FROM schema_migrations") == str(migrations),
              "schema_migrations")

        for d in daemons:
            d.start()
        sessions = [d.start_session(PROCEDURE) for d in daemons]
        archiver.start()

        # The kills: at drawn moments over the campaigns; PostgreSQL restarted after a third
        # and two thirds of them, with the archiver running.
        restarts = {kills // 3, 2 * kills // 3}
        for k in range(1, kills + 1):
            time.sleep(rng.uniform(0.1, 0.8))
            for d, s in zip(daemons, sessions):
                confirm_prompts(d, s)
            archiver.kill9()
            archiver.start()
            if k in restarts:
                time.sleep(rng.uniform(0.0, 0.3))
                pg.restart(down_s=0.5)
                print(f"kill {k}; PostgreSQL restarted")
        progress = [len(d.readings(s)) for d, s in zip(daemons, sessions)]
        print(f"{kills} kills done; readings committed so far: {progress}")
        check(min(progress) < READINGS, "the campaigns ended before the kills did: "
                                        f"{progress}")

        deadline = time.time() + scaled(240)
        while True:
            states = [confirm_prompts(d, s) for d, s in zip(daemons, sessions)]
            if all(st == "finished" for st in states):
                break
            check(time.time() < deadline, f"the campaigns did not finish: {states}")
            time.sleep(0.1)

        # The lag: an issue committed by each station, seen in PostgreSQL.
        lags = []
        for station, d, s in zip(STATIONS, daemons, sessions):
            d.cli("issue", s, "--signatory", "Li Wei")
            t0 = time.time()
            while pg.scalar(f"SELECT count(*) FROM issued_certificates WHERE station_id = "
                            f"'{station}' AND session_id = '{s}'") != "1":
                check(time.time() - t0 < scaled(10), f"{station}: the issue never arrived")
                time.sleep(0.02)
            lags.append(time.time() - t0)
        print("lag of an issue: " + ", ".join(f"{x:.2f} s" for x in lags))
        check(max(lags) <= scaled(2.0), f"lag {max(lags):.2f} s > 2 s")

        deadline = time.time() + scaled(20)
        while not caught_up(pg, daemons, sessions):
            check(time.time() < deadline, "the archive did not catch up with the journals")
            time.sleep(0.1)

        for station, d, s in zip(STATIONS, daemons, sessions):
            compare_readings(pg, station, d.database, s)
            for table in CHAINED:
                want = journal_rows(d.database, f"SELECT count(*) FROM {table} WHERE "
                                                "session_id = ?", (s,))[0][0]
                got = int(pg.scalar(f"SELECT count(*) FROM {table} WHERE station_id = "
                                    f"'{station}' AND session_id = '{s}'"))
                check(got == want, f"{station} {table}: {got} rows in PostgreSQL, {want} in "
                                   "the journal")
            pdf, xml, number = journal_rows(d.database, "SELECT pdf, xml, number FROM "
                                                        "issued_certificates WHERE session_id = ?",
                                            (s,))[0]
            row = pg.psql(f"SELECT encode(sha256(pdf), 'hex'), encode(sha256(convert_to(xml, "
                          f"'UTF8')), 'hex'), number FROM issued_certificates WHERE station_id = "
                          f"'{station}' AND session_id = '{s}'")[0]
            check(row == [hashlib.sha256(pdf).hexdigest(),
                          hashlib.sha256(xml.encode()).hexdigest(), number],
                  f"{station}: the issued certificate differs: {row}")
        shared = pg.psql("SELECT station_id, session_id FROM standards WHERE role = 'turntable' "
                         "AND serial = 'SIM-T-0001' ORDER BY station_id")
        check(shared == [[STATIONS[0], sessions[0]], [STATIONS[1], sessions[1]]],
              f"the shared standard's sessions: {shared}")

        log = archiver.text()
        check(log.count("reconnected to the database") >= 2,
              "the log does not say it reconnected twice:\n" + log[-3000:])
        check("lost the database connection" in log or "cannot reach the database" in log,
              "the log does not say it lost the database")

        r = archiver.cli("--verify")
        check(r.returncode == 0 and r.stdout.count("intact") == 2,
              f"--verify of the intact copy: {r.returncode}\n{r.stdout}{r.stderr}")

        # One reading altered in PostgreSQL: --verify names it.
        rid, seq = journal_rows(daemons[1].database, "SELECT id, chain_seq FROM readings WHERE "
                                                     "session_id = ? ORDER BY chain_seq LIMIT 1 "
                                                     "OFFSET 100", (sessions[1],))[0]
        archiver.stop()
        pg.psql(f"UPDATE readings SET gyro_deg = gyro_deg + 1e-6 WHERE station_id = "
                f"'{STATIONS[1]}' AND session_id = '{sessions[1]}' AND chain_seq = {seq}")
        r = archiver.cli("--verify")
        expected = (f"session {sessions[1]}: readings row {rid} (chain {seq}): altered")
        check(r.returncode == 1 and expected in r.stdout and r.stdout.count("intact") == 1,
              f"--verify after the alteration: {r.returncode}, expected {expected!r}:\n"
              f"{r.stdout}{r.stderr}")
        print("--verify names the altered reading: " + expected)
        print("PASS")
        return 0
    except BaseException:
        if archiver:
            sys.stderr.write("--- archiver log ---\n" + archiver.text()[-6000:] + "\n")
        sys.stderr.write("--- postgres log ---\n" + pg.log_text() + "\n")
        raise
    finally:
        if archiver and archiver.proc and archiver.proc.poll() is None:
            archiver.proc.kill()
            archiver.proc.wait()
        for d in daemons:
            d.close()
        pg.close()


if __name__ == "__main__":
    sys.exit(main())
