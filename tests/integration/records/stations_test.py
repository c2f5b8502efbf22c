"""The registers over two real stations (issue 26, "What it must show"): a scratch PostgreSQL
(pg_harness.py), two gyrocald daemons on the simulated station (ids bay-a and bay-b, the same
turntable SIM-T-0001 in both station files), archived by one `gyrocal-archive --once`. Station
bay-a calibrates SN-A1 and bay-b SN-B1 and then SN-A1 again (clause7/k-scale-factor, virtual
time); each is issued; bay-a's is then corrected. Then, read as a login role of gyrocal_reader:

- `gyrocal records certificates --serial SN-B1` finds bay-b's issued certificate, and its
  --write-pdf and --write-dcc are byte-identical to `gyrocal certificate` (and --xml) at bay-b;
  bay-a's two versions are each byte-identical to what `gyrocal certificate` gave before and
  after the correction;
- `used-by SIM-T-0001` finds the certificates of all three sessions, on both stations;
- `instrument SN-A1`'s K values (and U) equal the journals' results.json values, read here from
  each journal's SQLite file;
- `standards` lists SIM-T-0001 under both stations with config/sim.yaml's due date;
- the records page (`gyrocal-archive serve`, headless Chromium, page_harness.py) downloads
  bay-a's two versions' PDF and DCC, the replaced version's PDF by Tab and Enter alone, and
  bay-b's SN-A1 certificate (a number bay-a may use too): each file has the SHA-256 of what
  `gyrocal certificate` (--xml) gave at its station.

usage: stations_test.py BUILD_DIR SOURCE_DIR"""

import json
import os
import re
import sqlite3
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "archive"))
sys.path.insert(0, os.path.join(HERE, "..", "daemon"))
from daemon_harness import Daemon, run  # noqa: E402
from pg_harness import ScratchPostgres, pg_available  # noqa: E402
import page_harness as ph  # noqa: E402  (exits 77 without selenium)

SKIP = 77
PROCEDURE = "clause7/k-scale-factor"
TURNTABLE = "SIM-T-0001"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def make_daemon(build, source, station_id):
    lab = os.path.join(source, "config", "laboratory.yaml")
    d = Daemon(build, source, speed=0, extra_config=f"laboratory: {lab}\n")
    path = os.path.join(d.stations, "sim.yaml")
    with open(path) as f:
        text = f.read()
    head = "station:\n  name: gyrocal simulated station\n"
    check(head in text, "config/sim.yaml's station: section moved")
    with open(path, "w") as f:
        f.write(text.replace(head, head + f"  id: {station_id}\n", 1))
    return d


def calibrate(d, serial):
    r = d.cli("start", "--station", "sim", "--procedure", PROCEDURE, "--instrument-model",
              "FOG-1", "--instrument-serial", serial, "--operator", "alice", "--customer",
              "ACME Instruments")
    session = r.stdout.splitlines()[0].strip()
    d.cli("watch", session, timeout=180)
    check(d.status(session)["state"] == "finished", f"{serial}: {d.status(session)}")
    number = d.cli("issue", session, "--signatory", "Li Wei").stdout.strip()
    return session, number


def certificate(d, session, path, xml=False):
    d.cli("certificate", session, "--out", path, *(["--xml"] if xml else []))
    with open(path, "rb") as f:
        return f.read()


def journal_k(database, session):
    """K and its U from the session's results.json in the journal, read here with sqlite3."""
    db = sqlite3.connect(f"file:{database}?mode=ro", uri=True)
    try:
        text = db.execute("SELECT results_json FROM results WHERE session_id = ?",
                          (session,)).fetchone()[0]
    finally:
        db.close()
    item = next(i for i in json.loads(text)["items"] if i["id"] == "K")
    return item["value"], item["U"]


def page_downloads(archive, work, reader, want):
    """The records page's downloads of SN-A1's certificates: `want` maps (station, number,
    version, replaced_by) to the (PDF, DCC) bytes `gyrocal certificate` gave at the station."""
    downloads = os.path.join(work, "downloads")
    os.mkdir(downloads)
    tokens = os.path.join(work, "tokens.json")
    token = ph.token(archive, tokens)
    server, base = ph.serve(archive, tokens, reader)
    driver = None
    try:
        driver = ph.browser(downloads)
        driver.get(base + "/#token=" + token)
        driver.find_element(ph.By.ID, "cert-serial").send_keys("SN-A1")
        driver.find_element(ph.By.ID, "cert-find").click()
        ph.WebDriverWait(driver, 15, poll_frequency=0.1).until(
            lambda d: len(d.find_elements(ph.By.CSS_SELECTOR, "#certificates button.pdf")) ==
            len(want))
        (station, number, _, by), = [k for k in want if k[3]]
        tabs = ph.tab_to(driver, "cert-find", ph.label("pdf", number, 1, by))
        driver.switch_to.active_element.send_keys(ph.Keys.ENTER)
        got = ph.saved(downloads, ph.file_name(station, number, 1, by, "pdf"))
        check(ph.sha256(got) == ph.sha256(want[(station, number, 1, by)][0]),
              f"{station} {number} v1's PDF from the page differs from gyrocal certificate's")
        for (station, number, version, by), (pdf, dcc) in want.items():
            for kind, bytes_ in (("pdf", pdf), ("dcc", dcc)):
                if by and kind == "pdf":
                    continue  # the keyboard's, above
                ph.press(driver, station, number, kind)
                got = ph.saved(downloads, ph.file_name(station, number, version, by, kind))
                check(ph.sha256(got) == ph.sha256(bytes_),
                      f"{station} {number} v{version}'s {kind} from the page: sha256 "
                      f"{ph.sha256(got)}, gyrocal certificate's {ph.sha256(bytes_)}")
        urls = driver.execute_script(
            "return [location.href].concat(performance.getEntriesByType('resource')"
            ".map(e => e.name));")
        check(all(u.startswith(base + "/") for u in urls), f"a request to another origin: {urls}")
        return tabs
    finally:
        if driver is not None:
            driver.quit()
        ph.stop(server)


def main():
    build, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    why = pg_available()
    if why:
        print(f"SKIP: {why}")
        return SKIP
    with open(os.path.join(source, "config", "sim.yaml")) as f:
        due = re.search(r"serial: SIM-T-0001\n(?:  .*\n)*?  due: (\S+)", f.read()).group(1)
    work = tempfile.mkdtemp(prefix="records-stations-")
    gyrocal = os.path.join(build, "daemon", "cli", "gyrocal")
    archive = os.path.join(build, "archive", "gyrocal-archive")
    a, b = make_daemon(build, source, "bay-a"), make_daemon(build, source, "bay-b")
    with ScratchPostgres() as pg:
        try:
            config = os.path.join(work, "archive.yaml")
            with open(config, "w") as f:
                f.write(f'database: "{pg.uri()}"\npoll_ms: 200\njournals:\n'
                        f"  - {{ path: {a.database}, station: bay-a }}\n"
                        f"  - {{ path: {b.database}, station: bay-b }}\n")
            r = run([archive, "--config", config, "migrate"], 120)
            check(r.returncode == 0 and "applied migration 2\n" in r.stdout,
                  f"migrate: {r.stdout}{r.stderr}")
            a.start()
            b.start()
            sa, na = calibrate(a, "SN-A1")
            first_pdf = certificate(a, sa, os.path.join(work, "a-v1.pdf"))
            first_dcc = certificate(a, sa, os.path.join(work, "a-v1.xml"), xml=True)
            sb, nb = calibrate(b, "SN-B1")
            sb2, nb2 = calibrate(b, "SN-A1")
            r = a.cli("issue", sa, "--signatory", "Li Wei", "--replaces", na, "--correction",
                      "amendment", "--reason", "the customer's name corrected")
            na2 = r.stdout.strip()
            second_pdf = certificate(a, sa, os.path.join(work, "a-v2.pdf"))
            second_dcc = certificate(a, sa, os.path.join(work, "a-v2.xml"), xml=True)
            check(second_pdf != first_pdf, "the correction's PDF is the first's")
            b_pdf = certificate(b, sb, os.path.join(work, "b.pdf"))
            b_dcc = certificate(b, sb, os.path.join(work, "b.xml"), xml=True)
            b2 = (certificate(b, sb2, os.path.join(work, "b2.pdf")),
                  certificate(b, sb2, os.path.join(work, "b2.xml"), xml=True))

            r = run([archive, "--config", config, "--once"], 180)
            check(r.returncode == 0, f"gyrocal-archive --once: {r.stdout}{r.stderr}")
            pg.psql("CREATE ROLE quality_manager LOGIN IN ROLE gyrocal_reader")
            reader = pg.uri().rsplit("&user=", 1)[0] + "&user=quality_manager"

            def records(*args):
                r = run([gyrocal, "records", *args, "--database", reader], 60)
                check(r.returncode == 0, f"records {' '.join(args)}: {r.stdout}{r.stderr}")
                return json.loads(r.stdout) if "--json" in args else r.stdout

            # certificates --serial finds the issued one; its documents are the station's.
            got = records("certificates", "--serial", "SN-B1", "--json")["certificates"]
            check([(c["number"], c["station"], c["session"], c["version"], c["state"])
                   for c in got] == [(nb, "bay-b", sb, 1, "current")],
                  f"certificates --serial SN-B1: {got}")
            pdf, dcc = os.path.join(work, "r.pdf"), os.path.join(work, "r.xml")
            records("certificates", "--serial", "SN-B1", "--write-pdf", pdf, "--write-dcc", dcc)
            check(open(pdf, "rb").read() == b_pdf, "--write-pdf differs from gyrocal certificate")
            check(open(dcc, "rb").read() == b_dcc,
                  "--write-dcc differs from gyrocal certificate --xml")
            # bay-a's certificate and its correction: two versions, each as issued.
            got = records("certificates", "--serial", "SN-A1", "--station", "bay-a",
                          "--json")["certificates"]
            check([(c["number"], c["version"], c["state"], c["replaces"], c["replaced_by"])
                   for c in got] == [(na, 1, "replaced", "", na2), (na2, 2, "current", na, "")],
                  f"bay-a's versions: {got}")
            for version, want in ((1, first_pdf), (2, second_pdf)):
                records("certificates", "--number", na2, "--station", "bay-a", "--write-pdf",
                        pdf, "--version", str(version))
                check(open(pdf, "rb").read() == want, f"version {version}'s PDF differs")

            # used-by: every session that used the shared turntable, on both stations.
            got = records("used-by", TURNTABLE, "--json")["used_by"]
            check(sorted((u["station"], u["session"], u["number"]) for u in got) ==
                  sorted([("bay-a", sa, na), ("bay-a", sa, na2), ("bay-b", sb, nb),
                          ("bay-b", sb2, nb2)]), f"used-by {TURNTABLE}: {got}")

            # instrument: K and U as the journals' results.json state them.
            got = records("instrument", "SN-A1", "--json")["calibrations"]
            want = {("bay-a", sa): journal_k(a.database, sa),
                    ("bay-b", sb2): journal_k(b.database, sb2)}
            check(sorted((c["station"], c["session"]) for c in got) == sorted(want),
                  f"instrument SN-A1: {got}")
            for c in got:
                check((c["K"]["value"], c["K"]["U"]) == want[(c["station"], c["session"])],
                      f"{c['station']} {c['session']}: K {c['K']}, journal "
                      f"{want[(c['station'], c['session'])]}")

            # standards: the shared turntable under each station, with its due date.
            got = records("standards", "--json")["standards"]
            check({(s["station"], s["due"]) for s in got if s["serial"] == TURNTABLE} ==
                  {("bay-a", due), ("bay-b", due)}, f"standards: {got}")
            tabs = page_downloads(archive, work, reader,
                                  {("bay-a", na, 1, na2): (first_pdf, first_dcc),
                                   ("bay-a", na2, 2, ""): (second_pdf, second_dcc),
                                   ("bay-b", nb2, 1, ""): b2})
            print(f"two stations: {nb} found and written byte for byte, {na} in two versions, "
                  f"used-by {TURNTABLE}: 4 certificates, instrument SN-A1: K as journalled; "
                  f"the page's 6 downloads of SN-A1's ({na} v1 by keyboard, {tabs} Tabs) equal "
                  "gyrocal certificate's")
            return 0
        finally:
            a.close()
            b.close()


if __name__ == "__main__":
    sys.exit(main())
