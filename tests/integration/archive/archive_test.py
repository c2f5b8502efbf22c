"""gyrocal-archive against a real PostgreSQL server (issue 26 item 1, "What it must show"): a scratch
server this test starts itself (pg_harness.py), two gyrocald daemons on the simulated station, a
clause 7 campaign each (clause7/full, 249 readings, at 3000x in virtual time), archived by one
gyrocal-archive that is killed with SIGKILL 20 times at random moments during the campaigns while
PostgreSQL is restarted twice under it (and one daemon once, so its resumed session discards the
readings of the run it was in). Then:

- every reading is in PostgreSQL exactly once, compared row by row and column by column with the
  journals (read with sqlite3), and so is every row of every other chained table (counts);
- the issued certificates' PDF and DCC are byte-identical to the journals';
- both sessions' standards name the turntable they share (SIM-T-0001), each under its station;
- `gyrocal-archive --verify` finds both chains intact; after one reading is altered in
  PostgreSQL it names that reading (session, table, row, chain) and exits 1;
- the archiver's log says when it lost the database and when it reconnected;
- the archiver's lag behind a committing station (the issue) is at most 2 s;
- a stopped station's journal (no -wal) is copied whole by a user who may not write its folder;
- a journal listed under another station than its station file's is refused and leaves nothing
  of it under that name (no stations, journals or sessions row), only a refused_sessions row that
  `gyrocal records refused` (as a reader) lists with its reason, as the archiver's log says it,
  until the journal is listed under its own station and the session is copied.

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
    d = Daemon(build, source, speed=3000, extra_config=f"laboratory: {lab}\n")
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


def check_refusals(build, pg, work, journal, session):
    """A journal refused for its station into an empty database, the laboratory's first night:
    the refusal is the only row, the register says why, and it is over once archive.yaml lists
    the journal under its own station."""
    t0 = time.monotonic()
    exe = os.path.join(build, "archive", "gyrocal-archive")
    cli = os.path.join(build, "daemon", "cli", "gyrocal")
    pg.psql('CREATE DATABASE "refusals"', database="postgres")
    configs = {}
    for name, station in (("wrong", "bay-c"), ("right", STATIONS[1])):
        configs[name] = os.path.join(work, f"refusals-{name}.yaml")
        with open(configs[name], "w") as f:
            f.write(f'database: "{pg.uri("refusals")}"\njournals:\n  - {{ path: {journal}, '
                    f'station: {station} }}\n')
    r = run([exe, "--config", configs["wrong"], "migrate"], 60)
    check(r.returncode == 0, f"migrate of the refusals database: {r.stderr}")
    pg.psql("DO $$ BEGIN IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'quality_manager') "
            "THEN CREATE ROLE quality_manager LOGIN IN ROLE gyrocal_reader; END IF; END $$",
            database="refusals")
    reader = pg.uri("refusals").rsplit("&user=", 1)[0] + "&user=quality_manager"
    uuid = journal_rows(journal, "SELECT uuid FROM journal_identity")[0][0]
    reason = (f"session {session} was made on station '{STATIONS[1]}', not 'bay-c': not copied "
              "(check archive.yaml's journals)")

    def refused():
        r = run([cli, "records", "refused", "--database", reader, "--json"], 30)
        check(r.returncode == 0, f"gyrocal records refused: {r.returncode} {r.stderr}")
        return json.loads(r.stdout)["refused"]

    for attempt in (1, 2):
        r = run([exe, "--config", configs["wrong"], "--once"], 60)
        check(r.returncode == 1 and reason in r.stderr and "refused_sessions" in r.stderr,
              f"--once under the wrong station (attempt {attempt}): {r.returncode} {r.stderr}")
        rows = pg.psql("SELECT (SELECT count(*) FROM stations), (SELECT count(*) FROM journals),"
                       " (SELECT count(*) FROM sessions), (SELECT count(*) FROM readings),"
                       " (SELECT count(*) FROM station_keys)", database="refusals")
        check(rows == [["0", "0", "0", "0", "0"]],
              f"a refused journal left rows (stations, journals, sessions, readings, keys): "
              f"{rows}")
        got = refused()
        check(len(got) == 1 and got[0]["station"] == "bay-c" and got[0]["journal"] == uuid and
              got[0]["session"] == session and got[0]["journal_path"] == journal and
              got[0]["stated_station"] == STATIONS[1] and got[0]["reason"] == reason and
              got[0]["first_refused_at"] <= got[0]["last_refused_at"],
              f"gyrocal records refused, attempt {attempt}: {got}")
    text = run([cli, "records", "refused", "--database", reader], 30).stdout
    check("bay-c" in text and reason in text, f"gyrocal records refused's table: {text}")
    r = run([exe, "--config", configs["right"], "--once"], 60)
    check(r.returncode == 0, f"--once under the right station: {r.returncode} {r.stderr}")
    check(refused() == [] and pg.scalar("SELECT count(*) FROM refused_sessions",
                                        database="refusals") == "0",
          "the refusal outlived the session's copy")
    got = pg.scalar(f"SELECT count(*) FROM readings WHERE station_id = '{STATIONS[1]}' AND "
                    f"session_id = '{session}'", database="refusals")
    check(got == str(READINGS), f"the session put right: {got} readings")
    print(f"refused under bay-c twice: one row, '{reason}'; cleared by the copy under "
          f"{STATIONS[1]} ({time.monotonic() - t0:.1f} s)")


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
        # Every migration once (archive/migrations: the archive's and the registers' 002).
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
            if k == kills // 2:
                # bay-a's daemon killed too: its session resumes, discarding the readings of the
                # run it was in (their tombstones must take them out of the copy as well).
                daemons[0].kill9()
                daemons[0].start()
            if k in restarts:
                time.sleep(rng.uniform(0.0, 0.3))
                before = len(archiver.text())
                pg.restart(down_s=0.5)
                # The archiver running through the restart reconnects by itself, and says so,
                # before it is killed again.
                t0 = time.time()
                while "reconnected to the database" not in archiver.text()[before:]:
                    check(time.time() - t0 < scaled(15), "the archiver did not reconnect "
                          "after the restart:\n" + archiver.text()[before:])
                    time.sleep(0.05)
                print(f"kill {k}; PostgreSQL restarted, reconnected after "
                      f"{time.time() - t0:.1f} s")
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

        tombstones = journal_rows(daemons[0].database, "SELECT count(*) FROM chain_discarded")
        print(f"readings discarded by bay-a's resume: {tombstones[0][0]}")
        for station, d, s in zip(STATIONS, daemons, sessions):
            compare_readings(pg, station, d.database, s)
            for table in CHAINED + ("runs",):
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

        # --once with nothing new: exit 0. A journal listed under another station than its
        # station file's station.id: refused, exit 1, and nothing of it filed under that name.
        r = archiver.cli("--once")
        check(r.returncode == 0 and "0 session(s) copied" in r.stderr,
              f"--once with nothing new: {r.returncode} {r.stderr}")
        wrong = os.path.join(work, "wrong.yaml")
        with open(wrong, "w") as f:
            f.write(f'database: "{pg.uri()}"\njournals:\n  - {{ path: {daemons[1].database}, '
                    'station: bay-c }\n')
        r = run([archiver.exe, "--config", wrong, "--once"], 60)
        check(r.returncode == 1 and f"was made on station '{STATIONS[1]}', not 'bay-c'" in r.stderr,
              f"--once under the wrong station: {r.returncode} {r.stderr}")
        for table in ("stations", "journals", "sessions"):
            check(pg.scalar(f"SELECT count(*) FROM {table} WHERE station_id = 'bay-c'") == "0",
                  f"the refused journal left a {table} row under the wrong station")
        check_refusals(build, pg, work, daemons[1].database, sessions[1])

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

        # A stopped station (no -wal, no -shm) read by a user who may not write its folder, as
        # the unit's ReadOnlyPaths= makes it: copied whole into a second, empty database.
        check(daemons[0].term() == 0, "gyrocald did not stop on SIGTERM")
        check(not os.path.exists(daemons[0].database + "-wal"), "the stopped journal has a -wal")
        pg.psql('CREATE DATABASE "second"', database="postgres")
        for path, mode in ((daemons[0].dir, 0o755), (daemons[0].database, 0o644), (work, 0o755)):
            os.chmod(path, mode)
        second = os.path.join(work, "second.yaml")
        with open(second, "w") as f:
            f.write(f'database: "{pg.uri("second")}"\njournals:\n  - {{ path: '
                    f'{daemons[0].database}, station: {STATIONS[0]} }}\n')
        os.chmod(second, 0o644)
        r = run([archiver.exe, "--config", second, "migrate"], 60)
        check(r.returncode == 0, f"migrate of the second database: {r.stderr}")
        as_nobody = ["runuser", "-u", "nobody", "--"] if os.geteuid() == 0 else []
        r = run(as_nobody + [archiver.exe, "--config", second, "--once"], 60)
        got = pg.scalar(f"SELECT count(*) FROM readings WHERE session_id = '{sessions[0]}'",
                        database="second")
        check(r.returncode == 0 and got == str(READINGS),
              f"the stopped journal, read-only: exit {r.returncode}, {got} readings:\n{r.stderr}")
        check(not os.path.exists(daemons[0].database + "-wal"), "the archiver wrote a -wal")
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
