"""The station file through the daemon: checked whole before anything starts, and a session
certified from its journal's snapshot only.

- `start` on a station with a value that is not a number, a negative MPE, a 90° tilt, a
  misspelt key, a duplicate key or a bad driver parameter is refused with every problem at
  file:line:column, and no session (no journal row) is made. (These were accepted before: the
  session took every reading and ended `broken: cannot analyse the readings`.)
- A station path that is no longer a readable file (a directory, a missing file) is refused,
  naming it; never an empty snapshot.
- `gyrocald --check` checks every station file with the same checker, each error reported.
- The station file edited while a session runs (issue 12): the results' Type B inputs, the
  certificate's, and the recorded station SHA-256 are the snapshot's, not the edited file's.
- A driver's own lines are in the daemon's log under the station's and the device's name
  (issue 10), not on a stream of their own.

usage: station_test.py BUILD_DIR SOURCE_DIR"""

import hashlib
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon  # noqa: E402

K_SCALE = "clause7/k-scale-factor"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def line_number(text, prefix):
    """The 1-based number of the only line of `text` that starts with `prefix`."""
    hits = [i + 1 for i, line in enumerate(text.split("\n")) if line.startswith(prefix)]
    check(len(hits) == 1, f"{prefix!r} starts lines {hits} of the station file")
    return hits[0]


def replace_line(text, prefix, new):
    lines = text.split("\n")
    n = line_number(text, prefix)
    lines[n - 1] = new
    return "\n".join(lines)


def session_rows(database):
    db = sqlite3.connect(database)
    try:
        return db.execute("SELECT COUNT(*) FROM sessions").fetchone()[0]
    finally:
        db.close()


def start_req():
    return {"verb": "start", "station": "sim", "procedure": K_SCALE,
            "instrument_model": "FOG-1", "instrument_serial": "SN42", "operator": "alice"}


# Prefixes of config/sim.yaml's lines (two spaces: the station's own keys, not sim:'s).
MPE = "  mpe_arcsec:"
TILT = "  tilt_deg:"
GYRO_DRIVER = "  driver: { type: sim-gyro }"


def bad_stations(original):
    """(name, text, [(line, column, words...)]) with every place counted by hand from the
    line's text: "  mpe_arcsec: " is 14 characters (the value in column 15), "  tilt_deg: "
    12 (column 13), "  driver: { type: sim-gyro, " 28 and "poll_interval_ms: " 18 (the
    value in column 47); a key starts in column 3."""
    mpe = line_number(original, MPE)
    tilt = line_number(original, TILT)
    gyro = line_number(original, GYRO_DRIVER)
    bad_driver = "  driver: { type: sim-gyro, poll_interval_ms: 0 }"
    cases = [
        ("not a number", replace_line(original, MPE, "  mpe_arcsec: abc"),
         [(mpe, 15, "turntable.mpe_arcsec", "expected a number", "'abc'")]),
        ("negative MPE", replace_line(original, MPE, "  mpe_arcsec: -1"),
         [(mpe, 15, "turntable.mpe_arcsec", "out of range")]),
        ("90 degree tilt", replace_line(original, TILT, "  tilt_deg: 90"),
         [(tilt, 13, "gyro.tilt_deg", "out of range")]),
        ("misspelt key", replace_line(original, MPE, "  mpe_arcsecs: 0.10"),
         [(mpe, 3, "turntable.mpe_arcsecs", "unknown key")]),
        ("duplicate key", replace_line(original, MPE, "  mpe_arcsec: 0.10\n  mpe_arcsec: 0.5"),
         [(mpe + 1, 3, "turntable.mpe_arcsec", "duplicate key")]),
        ("bad driver parameter", replace_line(original, GYRO_DRIVER, bad_driver),
         [(gyro, 47, "gyro.driver.poll_interval_ms", "out of range")]),
    ]
    # All at once: every problem in one refusal, not just the first.
    every = replace_line(replace_line(replace_line(original, MPE, "  mpe_arcsec: abc"), TILT,
                                      "  tilt_deg: 90"), GYRO_DRIVER, bad_driver)
    cases.append(("three problems", every, [cases[0][2][0], cases[2][2][0], cases[5][2][0]]))
    return cases


def test_bad_stations_refused_at_start(d):
    station = os.path.join(d.stations, "sim.yaml")
    with open(station) as f:
        original = f.read()
    c = d.raw()
    for name, text, problems in bad_stations(original):
        with open(station, "w") as f:
            f.write(text)
        r = c.request(start_req())
        check(r.get("ok") is False, f"{name}: start accepted: {r}")
        check(r["error"]["code"] == "invalid_state", f"{name}: {r['error']}")
        message = r["error"]["message"]
        for line, column, *words in problems:
            where = f"{station}:{line}:{column}"
            check(where in message, f"{name}: the refusal does not name {where}: {message}")
            for w in words:
                check(w in message, f"{name}: the refusal lacks {w!r}: {message}")
        sessions = d.json("list")["sessions"]
        check(sessions == [], f"{name}: a refused start made a session: {sessions}")
        check(session_rows(d.database) == 0, f"{name}: a refused start wrote a journal row")
        print(f"{name}: refused ({message})")

    # Not a file any more: a directory, then nothing. Each is named, never an empty snapshot.
    os.remove(station)
    os.mkdir(station)
    r = c.request(start_req())
    check(r.get("ok") is False and station in r["error"]["message"]
          and "directory" in r["error"]["message"], f"a directory as the station: {r}")
    os.rmdir(station)
    r = c.request(start_req())
    check(r.get("ok") is False and station in r["error"]["message"]
          and "No such file" in r["error"]["message"], f"a missing station file: {r}")
    check(session_rows(d.database) == 0, "an unreadable station made a journal row")
    print(f"unreadable station: refused ({r['error']['message']})")

    # Put right, the same daemon starts on it (start reads the file again each time).
    with open(station, "w") as f:
        f.write(original)
    r = c.request(start_req())
    check(r.get("ok") is True, f"start on the restored station: {r}")
    c.request({"verb": "abort", "session": r["session"], "operator": "alice"})
    d.wait_for(r["session"], lambda s: s["state"] == "aborted", "the abort", 10)
    c.close()


def test_check_every_station_file(build, source):
    d = Daemon(build, source)
    try:
        gyrocald = d.gyrocald()
        r = subprocess.run([gyrocald, "--config", d.config, "--check"], capture_output=True,
                           text=True, timeout=60)
        check(r.returncode == 0, f"--check of the good station: {r.returncode} {r.stderr}")
        good = os.path.join(d.stations, "sim.yaml")
        check(f"{good}: valid" in r.stdout, f"--check stdout: {r.stdout}")
        with open(good) as f:
            original = f.read()
        name, text, problems = bad_stations(original)[-1]
        bad = os.path.join(d.stations, "bay2.yaml")
        with open(bad, "w") as f:
            f.write(text)
        r = subprocess.run([gyrocald, "--config", d.config, "--check"], capture_output=True,
                           text=True, timeout=60)
        check(r.returncode == 2, f"--check with a bad station: exit {r.returncode}: {r.stderr}")
        for line, column, *words in problems:
            where = f"{bad}:{line}:{column}"
            check(where in r.stderr, f"--check does not name {where}: {r.stderr}")
        errors = [l for l in r.stderr.splitlines() if l.startswith("gyrocald: error: ")]
        check(len(errors) == len(problems), f"{len(problems)} problems, errors: {errors}")
        check(f"{good}: valid" in r.stdout, f"the good station beside it: {r.stdout}")
        check(not os.path.exists(d.database), "--check created the journal")
        print(f"--check: {len(errors)} errors of {bad}, exit 2")
    finally:
        d.close()


def test_driver_lines_reach_the_daemon_log(build, source):
    d = Daemon(build, source)
    try:
        # Its turntable controller is not there; the protocols/ beside it are the daemon's. The
        # link logs the connect's failure at debug level only (it returns it, and the daemon
        # says it: "not available"), so the daemon logs at debug.
        shutil.copy(os.path.join(source, "tests", "data", "unplugged-station.yaml"),
                    os.path.join(d.stations, "bay2.yaml"))
        with open(d.config) as f:
            config = f.read()
        with open(d.config, "w") as f:
            f.write(config.replace("log: { level: info,", "log: { level: debug,"))
        d.start()  # the stations are probed (connected once) before the socket listens
        log = d.log_text()
        line = [l for l in log.splitlines() if "bay2.turntable: " in l]
        check(len(line) == 1, f"the turntable's lines in the log: {line}; log: {log}")
        check(" debug bay2.turntable: cannot open rtu /nonexistent/ttyUSB9 " in line[0],
              f"the turntable's line: {line[0]}")
        check("station bay2: " in log and "not available" in log, f"log: {log}")
        print(f"driver line in the daemon's log: {line[0]}")
    finally:
        d.close()


def pdf_text(path):
    return subprocess.run(["pdftotext", "-layout", path, "-"], capture_output=True, text=True,
                          check=True, timeout=60).stdout


def value_after(text, key):
    """The value column of the certificate's Type B row `key` (pdftotext -layout)."""
    rows = [line.split() for line in text.splitlines() if line.split()[:1] == [key]]
    check(len(rows) == 1, f"Type B rows for {key}: {rows}")
    return rows[0][1]


def test_edit_during_session_keeps_the_snapshot(build, source):
    # 417 s of station time at 20x: about 21 s, time to edit the file mid-session even on a
    # loaded machine (at 40x the session could end before the edit).
    d = Daemon(build, source, speed=20)
    out = tempfile.mkdtemp(prefix="gyrocald-snapshot-")
    try:
        d.start()
        station = os.path.join(d.stations, "sim.yaml")
        with open(station, "rb") as f:
            original = f.read()
        snapshot_sha = hashlib.sha256(original).hexdigest()
        session = d.start_session(K_SCALE)
        d.wait_for(session, lambda s: s["readings"]["committed"] >= 1, "reading 1", 60)
        text = original.decode()
        # config/sim.yaml states mpe 0.10 and tilt 0.1; the edit states 0.25 and 0.3.
        check(f"{MPE} 0.10" in text and f"{TILT} 0.1 " in text, "sim.yaml's Type B inputs")
        edited = replace_line(replace_line(text, MPE, "  mpe_arcsec: 0.25"), TILT,
                              "  tilt_deg: 0.3")
        with open(station, "w") as f:
            f.write(edited)
        edited_sha = hashlib.sha256(edited.encode()).hexdigest()
        check(d.status(session)["state"] == "running", "the session ended before the edit")
        s = d.wait_for(session, lambda s: s["state"] in ("finished", "broken"), "the end", 120)
        check(s["state"] == "finished", f"the session ended {s['state']}: {s['reason']}")
        d.cli("export", session, "--out", out)
        with open(os.path.join(out, "results.json")) as f:
            results = json.load(f)
        type_b = results["inputs"]["type_b"]
        check(type_b["turntable.mpe_arcsec"] == {"value": 0.10, "from": "station"},
              f"mpe {type_b['turntable.mpe_arcsec']} (the edit said 0.25)")
        check(type_b["gyro.tilt_deg"] == {"value": 0.1, "from": "station"},
              f"tilt {type_b['gyro.tilt_deg']} (the edit said 0.3)")
        recorded = results["session"]["station"]["sha256"]
        check(recorded == snapshot_sha, f"results.json records station sha256 {recorded}, "
              f"the snapshot's is {snapshot_sha} (the edited file's {edited_sha})")
        shown = d.json("show", session)["session"]
        check(shown["station_sha256"] == snapshot_sha, f"show: {shown['station_sha256']}")
        cert = pdf_text(os.path.join(out, "certificate.pdf"))
        # %g of 0.10 and of 0.1: "0.1".
        check(value_after(cert, "turntable.mpe_arcsec") == "0.1", "the certificate's MPE")
        check(value_after(cert, "gyro.tilt_deg") == "0.1", "the certificate's tilt")
        print(f"edit during the session: results and certificate from the snapshot "
              f"(sha256 {snapshot_sha[:12]}…, the edited file {edited_sha[:12]}…)")
    finally:
        d.close()
        shutil.rmtree(out, ignore_errors=True)


def main():
    build, source = sys.argv[1], sys.argv[2]
    t0 = time.time()
    d = Daemon(build, source)
    try:
        d.start()
        test_bad_stations_refused_at_start(d)
    finally:
        d.close()
    test_check_every_station_file(build, source)
    test_driver_lines_reach_the_daemon_log(build, source)
    test_edit_during_session_keeps_the_snapshot(build, source)
    print(f"station: ok in {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
