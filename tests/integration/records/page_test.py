"""The records page (issue 26 item 3; docs/records.md "The page") in headless Chromium: served by
`gyrocal-archive serve` on 127.0.0.1 over a scratch PostgreSQL whose archive records_fixture.py
generates (four stations of six sessions, five instruments). Its API refuses a request without a
token (401), with an unknown one (401) and with a console token of scope view (403, the token
written here in the tokens file's documented form); a token made by `gyrocal-archive token
create` (scope records) is used through the page's paste field. In the page: find a
certificate by serial, open the instrument's history from it, list the standards due before a
date, open a standard's used-by from that list; each table is checked against the fixture's
formulas. Each certificate version's row downloads its issued PDF and DCC (a corrected
certificate: both versions, the replaced one marked in its row and its file names), the
replaced version's PDF reached and pressed by keyboard alone; the files Chromium saved have the
SHA-256 of the bytes the fixture stored (its formulas, hashed here). The sessions the archiver
refused are listed with their reason. Every request the page made went to its own origin, and
its Content-Security-Policy allows no other.

usage: page_test.py BUILD_DIR SOURCE_DIR"""

import hashlib
import json
import os
import re
import secrets
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "archive"))
import records_fixture as fx  # noqa: E402
from pg_harness import PG_BIN, ScratchPostgres, pg_available  # noqa: E402

import page_harness as ph  # noqa: E402  (exits 77 without selenium)
from page_harness import By, WebDriverWait, browser, saved, sha256  # noqa: E402

SKIP = 77
STATIONS, SESSIONS, SERIALS = 4, 6, 5


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def get(base, path, token=None):
    req = urllib.request.Request(base + path)
    if token is not None:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, dict(r.headers), r.read()
    except urllib.error.HTTPError as e:
        return e.code, dict(e.headers), e.read()


def add_view_token(path):
    """A console token of scope view, written as daemon/tokens writes one (token_store.hpp):
    gct_ + 8 hex id + _ + 43 base64url; the file keeps a salt and SHA-256(salt || token)."""
    tid = secrets.token_hex(4)
    token = f"gct_{tid}_" + secrets.token_urlsafe(32)[:43]
    salt = secrets.token_bytes(16)
    with open(path) as f:
        doc = json.load(f)
    doc["tokens"].append({"id": tid, "name": "wall display", "scope": "view",
                          "operator": "wall display", "created_at": "2026-01-05T10:00:00Z",
                          "salt": salt.hex(),
                          "sha256": hashlib.sha256(salt + token.encode()).hexdigest()})
    with open(path, "w") as f:
        json.dump(doc, f)
    return token


def table(driver, id):
    """The rows of a table as lists of cell texts, the header left out."""
    return driver.execute_script(
        "return Array.from(document.getElementById(arguments[0]).rows).slice(1)"
        ".map(r => Array.from(r.cells).map(c => c.textContent));", id)


def wait_rows(driver, id, what, predicate):
    try:
        return WebDriverWait(driver, 15, poll_frequency=0.1).until(
            lambda d: (lambda rows: rows if predicate(rows) else False)(table(d, id)))
    except Exception as e:
        status = driver.find_element(By.ID, "status").text
        raise AssertionError(f"waiting for {what}: {table(driver, id)}; status {status!r}") \
            from e


def main():
    build, source = sys.argv[1], sys.argv[2]
    why = pg_available()
    if why:
        print(f"SKIP: {why}")
        return SKIP
    archive = os.path.join(build, "archive", "gyrocal-archive")
    work = tempfile.mkdtemp(prefix="records-page-")
    tokens = os.path.join(work, "tokens.json")
    downloads = os.path.join(work, "downloads")
    os.mkdir(downloads)
    server = None
    driver = None
    with ScratchPostgres() as pg:
        try:
            pg.migrate(build)
            r = subprocess.run([os.path.join(PG_BIN, "psql"), "-X", "-q", "-v",
                                "ON_ERROR_STOP=1", "-d", pg.uri()],
                               input=fx.load_sql(STATIONS, SESSIONS, SERIALS),
                               capture_output=True, text=True, timeout=300)
            check(r.returncode == 0, f"load: {r.stderr}")
            # A session the archiver refused (migration 003's row, as copier.cpp writes one).
            refusal = ("journal-09", "S0042", "bay-02",
                       "session S0042 was made on station 'bay-02', not 'bay-09': not copied "
                       "(check archive.yaml's journals)")
            pg.psql("INSERT INTO refused_sessions (station_id, journal_id, session_id, "
                    "journal_path, stated_station, reason) VALUES ('bay-09', '%s', '%s', "
                    "'/var/lib/gyrocald/journal.sqlite', '%s', '%s')"
                    % (refusal[0], refusal[1], refusal[2], refusal[3].replace("'", "''")))
            pg.psql("CREATE ROLE quality_manager LOGIN IN ROLE gyrocal_reader")
            reader = pg.uri().rsplit("&user=", 1)[0] + "&user=quality_manager"

            token = ph.token(archive, tokens)
            view = add_view_token(tokens)
            server, base = ph.serve(archive, tokens, reader)

            # The API's refusals, and the page's policy.
            code, headers, body = get(base, "/api/records/standards")
            check(code == 401 and "Bearer" in headers.get("WWW-Authenticate", ""),
                  f"no token: {code}")
            code, _, _ = get(base, "/api/records/standards", "gct_00000000_" + "A" * 43)
            check(code == 401, f"an unknown token: {code}")
            code, _, body = get(base, "/api/records/standards", view)
            check(code == 403 and b"records" in body, f"a view token: {code} {body!r}")
            code, _, _ = get(base, "/api/records/standards", token)
            check(code == 200, f"the records token: {code}")
            code, headers, page = get(base, "/")
            csp = headers.get("Content-Security-Policy", "")
            check(code == 200 and "default-src 'none'" in csp and "connect-src 'self'" in csp,
                  f"the page's policy: {csp!r}")
            check(not re.search(rb"(src|href)=\"(https?:)?//", page),
                  "the page names another origin")

            driver = browser(downloads)
            driver.get(base + "/")
            driver.find_element(By.ID, "token-input").send_keys(token)
            driver.find_element(By.ID, "token-use").click()

            # Find a certificate by serial (SN-0002: g = 2, 7, 12, 17, 22), then open the
            # instrument's history from it.
            serial = "SN-0002"
            gs = [g for g in range(STATIONS * SESSIONS) if fx.serial_of(g, SERIALS) == serial]
            driver.find_element(By.ID, "cert-serial").send_keys(serial)
            driver.find_element(By.ID, "cert-find").click()
            # Each station's first session's certificate is corrected once (version 2).
            numbers = sorted([f"GC-2026-{g + 1:05d}" for g in gs] +
                             [f"GC-2026-C{g + 1:05d}" for g in gs if g % SESSIONS == 0])
            check(len(numbers) > len(gs), f"the fixture corrects none of {serial}'s")
            rows = wait_rows(driver, "certificates", "certificates of " + serial,
                             lambda rows: len(rows) == len(numbers))
            check(sorted(r[0] for r in rows) == numbers, f"certificates of {serial}: {rows}")
            versions = {r[0]: (r[1], r[2]) for r in rows}
            for g in gs:
                if g % SESSIONS == 0:
                    check(versions[f"GC-2026-{g + 1:05d}"] == ("1", "replaced") and
                          versions[f"GC-2026-C{g + 1:05d}"] == ("2", "current"),
                          f"versions of GC-2026-{g + 1:05d}: {versions}")

            # Each version's issued PDF and DCC. The corrected one (g = 12: station 2's first
            # session): version 1 replaced by C00013, marked in its row and its file's name.
            check(len(driver.find_elements(By.CSS_SELECTOR, "#certificates button.pdf")) ==
                  len(numbers) and
                  len(driver.find_elements(By.CSS_SELECTOR, "#certificates button.dcc")) ==
                  len(numbers), "a certificate row without its download buttons")
            g = next(g for g in gs if g % SESSIONS == 0)
            old, new = f"GC-2026-{g + 1:05d}", f"GC-2026-C{g + 1:05d}"
            marked = driver.execute_script(
                "return Array.from(document.querySelectorAll('#certificates tr.replaced'))"
                ".map(r => [r.cells[0].textContent, r.querySelector('button.pdf').textContent,"
                " r.querySelector('button.pdf').getAttribute('aria-label')]);")
            check(any(m[0] == old and "replaced" in m[1] and f"replaced by {new}" in m[2]
                      for m in marked) and all(m[0].startswith("GC-2026-0") for m in marked),
                  f"the replaced versions' rows: {marked}")
            # Keyboard alone: Tab from the Find button to the replaced version's PDF, Enter.
            tabs = ph.tab_to(driver, "cert-find", ph.label("pdf", old, 1, new))
            driver.switch_to.active_element.send_keys(ph.Keys.ENTER)
            dcc = ("<dcc:item/>" * 400).encode()  # load_sql's xml, the same for every version
            station = f"bay-{g // SESSIONS:02d}"
            got = saved(downloads, ph.file_name(station, old, 1, new, "pdf"))
            check(sha256(got) == sha256(fx.pdf_of(g)),
                  f"{old} v1's PDF: sha256 {sha256(got)}, stored {sha256(fx.pdf_of(g))}")
            # The DCC of the same row, and the current version's PDF and DCC, by mouse.
            for number, version, by, kind, want in ((old, 1, new, "dcc", dcc),
                                                    (new, 2, "", "pdf",
                                                     fx.pdf_of(g, corrected=True)),
                                                    (new, 2, "", "dcc", dcc)):
                ph.press(driver, station, number, kind)
                got = saved(downloads, ph.file_name(station, number, version, by, kind))
                check(sha256(got) == sha256(want),
                      f"{number} v{version}'s {kind}: sha256 {sha256(got)}, stored "
                      f"{sha256(want)}")
            check(sha256(fx.pdf_of(g)) != sha256(fx.pdf_of(g, corrected=True)),
                  "the fixture's two versions have the same PDF")
            print(f"downloads: {old} v1 (replaced; PDF by keyboard, {tabs} Tabs) and {new} v2, "
                  "PDF and DCC each equal to the stored bytes")

            # The refused session, with its reason.
            rows = wait_rows(driver, "refused", "the refused sessions",
                             lambda rows: len(rows) == 1 and rows[0][0] != "none")
            check(rows[0][1:4] == ["bay-09", refusal[1], refusal[2]] and rows[0][5] == refusal[3],
                  f"the refused sessions: {rows}")

            driver.find_element(By.CSS_SELECTOR, "#certificates a.link").click()
            rows = wait_rows(driver, "history", "the history of " + serial,
                             lambda rows: len(rows) == len(gs))
            want = sorted(gs, key=lambda g: (fx.day_of(g), g))
            check([r[0] for r in rows] == [fx.day_of(g) for g in want], f"history dates {rows}")
            for r, g in zip(rows, want):
                k = float(r[4].split("±")[0])
                check(abs(k - fx.k_of(g)) < 1e-4, f"history K {r[4]}, not {fx.k_of(g)}")
            check(serial in driver.find_element(By.ID, "history-title").text, "history title")

            # The standards due before a date, soonest first; a standard opens its used-by.
            cut = "2026-06-01"
            want = sorted((fx.due_of(s, role), f"bay-{s:02d}", role, fx.standard_serial(s, role))
                          for s in range(STATIONS)
                          for role in ("turntable", "trigger", "environment")
                          if fx.due_of(s, role) < cut)
            check(len(want) >= 3, f"the fixture's standards due before {cut}: {want}")
            driver.find_element(By.ID, "due-before").send_keys(cut)
            driver.find_element(By.ID, "standards-load").click()
            rows = wait_rows(driver, "standards", "the standards due before " + cut,
                             lambda rows: len(rows) == len(want))
            check([tuple(r[:4]) for r in rows] == want, f"standards due: {rows}")
            driver.find_element(By.CSS_SELECTOR, "#standards a.link").click()
            first_station = int(want[0][1][4:])
            used = [fx.index(first_station, n, SESSIONS) for n in range(SESSIONS)]
            numbers = sorted([f"GC-2026-{g + 1:05d}" for g in used] +
                             [f"GC-2026-C{g + 1:05d}" for g in used if g % SESSIONS == 0])
            rows = wait_rows(driver, "used-by", "used-by " + want[0][3],
                             lambda rows: len(rows) == len(numbers))
            check(sorted(r[0] for r in rows) == numbers, f"used-by {want[0][3]}: {rows}")

            # Every request went to the page's own origin.
            urls = driver.execute_script(
                "return [location.href].concat(performance.getEntriesByType('resource')"
                ".map(e => e.name));")
            # A download is a blob: of the page's own origin (blob:http://127.0.0.1:PORT/...).
            check(len(urls) > 3 and all(u.startswith(base + "/") or
                                        u.startswith("blob:" + base + "/") for u in urls),
                  f"a request to another origin: {urls}")
            check(sum("/api/records/document?" in u for u in urls) == 4,
                  f"the four downloads' requests: {urls}")
            print(f"page: {len(urls) - 1} requests, all to {base}; certificates, downloads, "
                  "refused, history, standards due, used-by: ok")
            return 0
        finally:
            if driver is not None:
                driver.quit()
            if server is not None:
                ph.stop(server)
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    t0 = time.monotonic()
    code = main()
    print(f"{time.monotonic() - t0:.1f} s")
    sys.exit(code)
