"""Issue and sign-off through the daemon (issue 12; ISO/IEC 17025 7.8.2, 7.8.4, 7.8.8): a station
whose turntable is past its due date is refused at `start` and runs with `--override`; the
override is journalled as an event and printed on page 1; the finished session's certificate is a
draft until a signatory of the laboratory file issues it; issuing gives the laboratory's next
number (config/laboratory.yaml: GC-{year}-{serial:4}, so GC-<this year>-0001, worked out here
from the format, not read back) on every page and freezes it; a second issue is refused; a
correction names what it replaces and takes the next number; the DCC of each validates against
the PTB schema offline (xmllint); the journal's chain stays intact.

usage: issue_test.py BUILD_DIR SOURCE_DIR"""

import datetime
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402

K_SCALE = "clause7/k-scale-factor"
REASON = "turntable recalibration booked for 2027-01-05; checked against the angle standard"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def pdf_text(path, first=1, last=0):
    args = ["pdftotext", "-layout", "-f", str(first)]
    if last:
        args += ["-l", str(last)]
    out = subprocess.run(args + [path, "-"], capture_output=True, text=True, check=True,
                         timeout=60).stdout
    return " ".join(out.split())  # a phrase matches wherever the page wraps it


def pages(path):
    info = subprocess.run(["pdfinfo", path], capture_output=True, text=True, check=True,
                          timeout=60).stdout
    return int(re.search(r"Pages:\s+(\d+)", info).group(1))


def validate_dcc(source, path):
    env = dict(os.environ, XML_CATALOG_FILES=os.path.join(source, "data", "dcc", "catalog.xml"))
    r = subprocess.run(["xmllint", "--nonet", "--noout", "--schema",
                        os.path.join(source, "data", "dcc", "dcc.xsd"), path],
                       capture_output=True, text=True, env=env, timeout=120)
    check(r.returncode == 0, f"{path} does not validate: {r.stdout}{r.stderr}")


def main():
    build, source = sys.argv[1], sys.argv[2]
    lab = os.path.join(source, "config", "laboratory.yaml")
    d = Daemon(build, source, speed=0, extra_config=f"laboratory: {lab}\n")
    station = os.path.join(d.stations, "sim.yaml")
    with open(station) as f:
        text = f.read()
    due = "  due: 2030-06-30\n  driver: { type: sim-turntable }"
    check(due in text, "config/sim.yaml's turntable due date moved")
    with open(station, "w") as f:
        f.write(text.replace(due, "  due: 2026-01-31\n  driver: { type: sim-turntable }"))
    out = tempfile.mkdtemp(prefix="issue-test-")
    try:
        # Issue 30 item 3: the laboratory's DCC key, at its default place beside the journal.
        dcc_key = os.path.join(d.dir, "dcc-key.pem")
        r = run([d.gyrocal(), "key", "create", "--dcc", "--out", dcc_key, "--name", "Issue Lab"],
                120)
        check(r.returncode == 0, f"key create --dcc: {r.stdout}{r.stderr}")
        d.start()
        start = ["start", "--station", "sim", "--procedure", K_SCALE, "--instrument-model",
                 "FOG-1", "--instrument-serial", "SN42", "--operator", "alice",
                 "--manufacturer", "Example Gyro Works", "--customer", "ACME Instruments",
                 "--customer-address", "2 Customer Street"]
        r = d.cli(*start, check=False)
        check(r.returncode == 1, f"start with a standard past due exited {r.returncode}")
        check("was due 2026-01-31" in r.stderr and "serial SIM-T-0001" in r.stderr,
              f"start's refusal does not name the standard and its date: {r.stderr}")

        r = d.cli(*start, "--override", REASON)
        session = r.stdout.splitlines()[0].strip()
        d.cli("watch", session, timeout=120)
        overrides = d.events(session, "override")
        check(len(overrides) == 1 and REASON in overrides[0]["reason"],
              f"override events: {overrides}")

        # The draft.
        d.cli("export", session, "--out", os.path.join(out, "draft"))
        draft = os.path.join(out, "draft", "certificate.pdf")
        check("DRAFT: not issued" in pdf_text(draft, 1, 1), "the draft does not say so")
        validate_dcc(source, os.path.join(out, "draft", "certificate.xml"))

        # Issue: a signatory of the laboratory only.
        r = d.cli("issue", session, "--signatory", "Mallory", check=False)
        check(r.returncode == 1 and "not a signatory" in r.stderr and "Li Wei" in r.stderr,
              f"issue by a non-signatory: exit {r.returncode}, {r.stderr}")
        year = datetime.datetime.now(datetime.timezone.utc).year
        first = f"GC-{year}-0001"
        r = d.cli("issue", session, "--signatory", "Li Wei")
        check(r.stdout.strip() == first, f"issue printed {r.stdout!r}, expected {first}")
        r = d.cli("issue", session, "--signatory", "Li Wei", check=False)
        check(r.returncode == 1 and f"issued already, as {first}" in r.stderr,
              f"a second issue: exit {r.returncode}, {r.stderr}")

        d.cli("export", session, "--out", os.path.join(out, "issued"))
        issued = os.path.join(out, "issued", "certificate.pdf")
        page1 = pdf_text(issued, 1, 1)
        # Appendix B's footer: a U with k = 2 states its coverage probability; a U that is the
        # Monte Carlo's interval states "p = 95 %, Monte Carlo" and no k (issue 23.2).
        footer = page1[page1.find("Measurement uncertainty of the angular position deviation"):]
        footer = " ".join(footer.split())[:300]
        # (This campaign has no 7.5 repeats, so its E has no U and says so.)
        check(("k = 2" in footer and "coverage probability approximately 95 %" in footer)
              or ("Monte Carlo" in footer and "p = 95 %" in footer and "k =" not in footer)
              or "not evaluated (needs the 7.5 repeats)" in footer,
              f"the footer's U: {footer!r}")
        for s in ["gyrocal demonstration laboratory", "ACME Instruments, 2 Customer Street",
                  "Example Gyro Works", "SN42", first, "标度因数",
                  "Override: turntable", REASON, "(alice)"]:
            check(s in page1, f"page 1 lacks {s!r}: {page1[:3000]}")
        check("DRAFT" not in page1, "the issued certificate still says DRAFT")
        check("Li Wei, technical manager" in pdf_text(issued, 1, 2), "no signatory")
        n = pages(issued)
        for i in range(1, n + 1):
            t = pdf_text(issued, i, i)
            check(f"page {i} of {n}" in t and f"Certificate No. {first}" in t,
                  f"page {i} lacks 'page {i} of {n}' or the number")
        xml = os.path.join(out, "issued", "certificate.xml")
        validate_dcc(source, xml)
        with open(xml) as f:
            text = f.read()
        check(f"<dcc:uniqueIdentifier>{first}</dcc:uniqueIdentifier>" in text,
              "the DCC's unique identifier is not the number")
        # Signed, and so refused after a digit of a si:value is changed, by both tools.
        draft_xml = os.path.join(out, "draft", "certificate.xml")
        with open(draft_xml) as f:
            check("ds:Signature" not in f.read(), "the draft's DCC is signed")
        tools = [lambda f: run(["xmlsec1", "--verify", "--trusted-pem", dcc_key + ".crt", f], 60),
                 lambda f: run([d.gyrocal(), "verify", "--dcc", f, "--cert", dcc_key + ".crt"],
                               60)]
        for tool in tools:
            r = tool(xml)
            check(r.returncode == 0, f"the issued DCC does not verify: {r.stdout}{r.stderr}")
        check("signed by /CN=Issue Lab" in tools[1](xml).stdout, "verify --dcc names no signer")
        at = text.index("<si:value>") + len("<si:value>")
        while not text[at].isdigit():
            at += 1
        changed = os.path.join(out, "changed.xml")
        with open(changed, "w") as f:
            f.write(text[:at] + ("8" if text[at] == "9" else chr(ord(text[at]) + 1)) +
                    text[at + 1:])
        for tool in tools:
            r = tool(changed)
            check(r.returncode != 0, f"a changed DCC verifies: {r.stdout}{r.stderr}")

        # A correction: the next number, naming the one it amends.
        second = f"GC-{year}-0002"
        r = d.cli("issue", session, "--signatory", "Anna Schmidt", "--replaces", first,
                  "--correction", "amendment", "--reason", "the customer's address corrected")
        check(r.stdout.strip() == second, f"the correction printed {r.stdout!r}")
        r = d.cli("issue", session, "--signatory", "Li Wei", "--replaces", first,
                  "--correction", "substitution", "--reason", "again", check=False)
        check(r.returncode == 1 and "is not session" in r.stderr,
              f"replacing a replaced certificate: exit {r.returncode}, {r.stderr}")
        d.cli("certificate", session, "--out", os.path.join(out, "amended.pdf"))
        amended = pdf_text(os.path.join(out, "amended.pdf"), 1, 1)
        check(f"This certificate amends certificate {first}: the customer's address corrected"
              in amended and second in amended, f"the amendment's page 1: {amended[:2000]}")
        d.cli("certificate", session, "--xml", "--out", os.path.join(out, "amended.xml"))
        validate_dcc(source, os.path.join(out, "amended.xml"))

        issues = d.events(session, "issue")
        check(len(issues) == 2 and first in issues[0]["reason"] and second in issues[1]["reason"]
              and "amendment" in issues[1]["reason"], f"issue events: {issues}")
        shown = d.cli("show", session).stdout
        check(f"certificate {first} issued" in shown and f"amendment of {first}" in shown and
              "customer    ACME Instruments" in shown and "override    turntable" in shown,
              f"show: {shown[:1500]}")
        r = d.cli("verify", session)
        check("intact" in r.stdout, f"verify: {r.stdout}")
        print(f"issue: {first} then {second} (amendment), {n} pages, DCCs valid, chain intact")
    finally:
        d.close()


if __name__ == "__main__":
    main()
