"""The registers against a real PostgreSQL (issue 26 item 2; gyrocal-records(1)), on an archive
whose rows records_fixture.py generates from formulas: six stations of ten sessions, seven
instruments, the environment sensor ENV-00 shared by stations 0 and 5, every station's first
certificate corrected once. Every answer is checked against what the formulas give, worked out
here (the certificates' numbers, versions, states and what replaced what; each PDF's and DCC's
bytes; the instrument's K with its U and date; the standards by due date; the recall of a
shared standard), never against the registers' own output. The commands connect as a login role
of gyrocal_reader, which may only SELECT (migration 002), and a write as that role is refused.

usage: registers_test.py BUILD_DIR SOURCE_DIR"""

import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "archive"))
import records_fixture as fx  # noqa: E402
from pg_harness import PG_BIN, ScratchPostgres, pg_available  # noqa: E402

SKIP = 77
STATIONS, SESSIONS, SERIALS = 6, 10, 7


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def psql_script(pg, sql):
    r = subprocess.run([os.path.join(PG_BIN, "psql"), "-X", "-q", "-v", "ON_ERROR_STOP=1",
                        "-d", pg.uri()], input=sql, capture_output=True, text=True, timeout=300)
    check(r.returncode == 0, f"psql: {r.stderr}")


def expected_certificates():
    """Every certificate the fixture issues: number -> its fields, from the formulas."""
    out = {}
    for s in range(STATIONS):
        for n in range(SESSIONS):
            g = fx.index(s, n, SESSIONS)
            first = f"GC-2026-{g + 1:05d}"
            corrected = n % 25 == 0
            station = f"bay-{s:02d}"
            out[first] = dict(station=station, session=f"S{n:04d}", version=1,
                              state="replaced" if corrected else "current", replaces="",
                              replaced_by=f"GC-2026-C{g + 1:05d}" if corrected else "",
                              serial=fx.serial_of(g, SERIALS), g=g, day=fx.day_of(g))
            if corrected:
                out[f"GC-2026-C{g + 1:05d}"] = dict(
                    station=station, session=f"S{n:04d}", version=2, state="current",
                    replaces=first, replaced_by="", serial=fx.serial_of(g, SERIALS), g=g,
                    day=fx.day_of(g + 1))
    return out


def main():
    build, source = sys.argv[1], sys.argv[2]
    why = pg_available()
    if why:
        print(f"SKIP: {why}")
        return SKIP
    gyrocal = os.path.join(build, "daemon", "cli", "gyrocal")
    out = tempfile.mkdtemp(prefix="records-test-")
    with ScratchPostgres() as pg:
        pg.migrate(build)  # gyrocal-archive migrate: every migration, the registers' 002 too
        psql_script(pg, fx.load_sql(STATIONS, SESSIONS, SERIALS))
        pg.psql("CREATE ROLE quality_manager LOGIN IN ROLE gyrocal_reader")
        reader = pg.uri().rsplit("&user=", 1)[0] + "&user=quality_manager"
        r = subprocess.run([os.path.join(PG_BIN, "psql"), "-X", "-d", reader, "-c",
                            "DELETE FROM standards"], capture_output=True, text=True, timeout=60)
        check(r.returncode != 0 and "permission denied" in r.stderr,
              f"gyrocal_reader may write: {r.returncode} {r.stderr}")

        def records(*args, code=0):
            r = subprocess.run([gyrocal, "records", *args, "--database", reader],
                               capture_output=True, text=True, timeout=60)
            check(r.returncode == code, f"gyrocal records {' '.join(args)} exited "
                                        f"{r.returncode}, not {code}: {r.stdout}{r.stderr}")
            return json.loads(r.stdout) if "--json" in args else r.stdout

        certs = expected_certificates()

        # certificates --serial: every certificate of the instrument, each version and state.
        serial = "SN-0003"
        got = records("certificates", "--serial", serial, "--json")["certificates"]
        want = {k: v for k, v in certs.items() if v["serial"] == serial}
        check(len(want) >= 8 and any(v["version"] == 2 for v in want.values()),
              f"the fixture gives {serial} {len(want)} certificates, one corrected")
        check(sorted(c["number"] for c in got) == sorted(want),
              f"certificates --serial {serial}: {[c['number'] for c in got]}, not {sorted(want)}")
        for c in got:
            w = want[c["number"]]
            for key in ("station", "session", "version", "state", "replaces", "replaced_by"):
                check(c[key] == w[key], f"{c['number']}: {key} {c[key]!r}, not {w[key]!r}")
            check(c["issued_at"].startswith(w["day"]), f"{c['number']}: issued {c['issued_at']}")
            check(c["customer"] == f"Customer {w['g'] % 40}", f"{c['number']}: {c['customer']}")
        check([c["issued_at"] for c in got] == sorted(c["issued_at"] for c in got),
              "certificates are not in the order they were issued")
        text = records("certificates", "--serial", serial)
        check(all(n in text for n in want), f"the table misses a number: {text}")

        # --number, --station, --customer, --since/--until filter as the formulas say.
        one = records("certificates", "--number", "GC-2026-00013", "--json")["certificates"]
        check([c["number"] for c in one] == ["GC-2026-00013"], f"--number: {one}")
        st = records("certificates", "--station", "bay-02", "--json")["certificates"]
        check(len(st) == SESSIONS + 1 and all(c["station"] == "bay-02" for c in st),
              f"--station bay-02: {len(st)} certificates")
        since, until = "2024-01-20", "2024-02-10"
        dated = records("certificates", "--since", since, "--until", until,
                        "--json")["certificates"]
        want_dated = sorted(k for k, v in certs.items() if since <= v["day"] <= until)
        check(0 < len(want_dated) < len(certs), f"--since/--until chooses {len(want_dated)}")
        check(sorted(c["number"] for c in dated) == want_dated,
              f"--since/--until: {sorted(c['number'] for c in dated)}, not {want_dated}")
        cust = records("certificates", "--customer", "customer 17", "--json")["certificates"]
        want_cust = sorted(k for k, v in certs.items() if v["g"] % 40 == 17)
        check(sorted(c["number"] for c in cust) == want_cust, f"--customer: {cust}")

        # The PDF and DCC of any version, byte for byte (the fixture's bytes, made here).
        corrected = "GC-2026-C00011"  # station 1's first session: g = 10
        for version, is_correction in ((1, False), (2, True)):
            pdf = os.path.join(out, f"v{version}.pdf")
            records("certificates", "--number", corrected, "--write-pdf", pdf, "--version",
                    str(version))
            check(open(pdf, "rb").read() == fx.pdf_of(10, is_correction),
                  f"version {version}'s PDF differs from the one issued")
        pdf = os.path.join(out, "own.pdf")
        dcc = os.path.join(out, "own.xml")
        records("certificates", "--number", "GC-2026-00011", "--write-pdf", pdf, "--write-dcc",
                dcc)
        check(open(pdf, "rb").read() == fx.pdf_of(10), "GC-2026-00011's own PDF differs")
        check(open(dcc, "rb").read() == b"<dcc:item/>" * 400, "GC-2026-00011's DCC differs")
        records("certificates", "--serial", serial, "--write-pdf", pdf, code=1)  # finds several
        records("certificates", "--number", corrected, "--write-pdf", pdf, "--version", "3",
                code=1)
        records("certificates", "--since", "2024-13-45x", code=2)

        # instrument: every calibration, oldest first, with K and its U from the result value.
        got = records("instrument", serial, "--json")["calibrations"]
        want_g = sorted((g for g in range(STATIONS * SESSIONS)
                         if fx.serial_of(g, SERIALS) == serial),
                        key=lambda g: (fx.day_of(g), g))
        check([c["date"] for c in got] == [fx.day_of(g) for g in want_g],
              f"instrument {serial}: dates {[c['date'] for c in got]}")
        for c, g in zip(got, want_g):
            check(abs(c["K"]["value"] - fx.k_of(g)) < 1e-9 and c["K"]["U"] == 0.011,
                  f"instrument {serial}: K {c['K']}, not {fx.k_of(g)} ± 0.011")
            check(abs(c["E"]["value"] - (1.5 + 0.001 * (g % 100))) < 1e-9, f"E {c['E']}")
            n = g % SESSIONS
            check(c["number"] == (f"GC-2026-C{g + 1:05d}" if n % 25 == 0 else
                                  f"GC-2026-{g + 1:05d}"), f"current certificate {c['number']}")
        plot = os.path.join(out, "history.svg")
        records("instrument", serial, "--plot", plot)
        check(b"<svg" in open(plot, "rb").read(), "the plot is not an SVG")
        records("instrument", serial, "--plot", os.path.join(out, "history.pdf"))
        check(open(os.path.join(out, "history.pdf"), "rb").read(5) == b"%PDF-", "not a PDF")

        # standards: each station's, soonest due first; --due-before cuts the list.
        got = records("standards", "--json")["standards"]
        want = sorted(((fx.due_of(s, role), f"bay-{s:02d}", role, fx.standard_serial(s, role))
                       for s in range(STATIONS)
                       for role in ("turntable", "trigger", "environment")))
        check([(x["due"], x["station"], x["role"], x["serial"]) for x in got] == want,
              f"standards: {got}")
        cut = "2026-06-01"
        got = records("standards", "--due-before", cut, "--json")["standards"]
        check([x["due"] for x in got] == [w[0] for w in want if w[0] < cut],
              f"standards --due-before {cut}: {got}")

        # used-by: the recall of the shared sensor, across both its stations.
        got = records("used-by", "ENV-00", "--json")["used_by"]
        want = sorted(k for k, v in certs.items() if v["station"] in ("bay-00", "bay-05"))
        check(len(want) == 2 * (SESSIONS + 1), f"the fixture's ENV-00 certificates: {want}")
        check(sorted(u["number"] for u in got) == want, f"used-by ENV-00: {got}")
        check({u["station"] for u in got} == {"bay-00", "bay-05"}, "used-by: stations")
        since = fx.day_of(fx.index(5, 4, SESSIONS))
        got = records("used-by", "ENV-00", "--since", since, "--json")["used_by"]
        want = sorted(k for k, v in certs.items()
                      if v["station"] in ("bay-00", "bay-05") and v["day"] >= since)
        check(sorted(u["number"] for u in got) == want, f"used-by --since {since}: {got}")

        # refused: none in the fixture; on an archive whose schema predates migration 003 (its
        # table dropped here, as the owner) it says to migrate, and the other registers answer.
        check(records("refused", "--json") == {"refused": []}, "refused: the fixture has none")
        check(records("refused").strip() == "(none)", "refused: the table's '(none)'")
        pg.psql("DROP TABLE refused_sessions")
        r = subprocess.run([gyrocal, "records", "refused", "--database", reader],
                           capture_output=True, text=True, timeout=60)
        check(r.returncode == 1 and "gyrocal-archive migrate" in r.stderr,
              f"refused before migration 003: {r.returncode} {r.stderr}")
        check(len(records("standards", "--json")["standards"]) > 0,
              "standards before migration 003")

        # An archive that cannot be reached: exit 1, saying so.
        r = subprocess.run([gyrocal, "records", "standards", "--database",
                            f"host={out} port=1 dbname=none"],
                           capture_output=True, text=True, timeout=60)
        check(r.returncode == 1 and "cannot reach the archive" in r.stderr,
              f"unreachable: {r.returncode} {r.stderr}")
    print("registers: certificates, versions, documents, instrument, standards, used-by, "
          "refused: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
