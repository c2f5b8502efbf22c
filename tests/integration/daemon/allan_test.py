"""Issue 27 items 1, 2, 4 and 5 through gyrocald: a simulated station with sim.gyro.noise runs
procedures/supplementary/allan.yaml (7.3's warm-up of 1 h, then 2 h of the gyro's counts at
100 Hz, 720 000 samples) in virtual time, and the analysis recovers the coefficients the sim was
given within their stated expanded uncertainty U = 2u.

Why two runs. The IEEE 952 slope method reads a term only where σ(τ) lies on its line (each
octave's slope within 0.1 of it) for two octaves or more. Two terms whose lines differ by 1/2 in
slope change places in 4 octaves (one term's variance from 4 times the other's to a quarter:
a factor 16 at 2× per octave); N (−1/2) and K (+1/2) do it in 2. N, the flat B and K in one
record need 2 + 4 + 2 + 4 + 2 = 14 octaves on which the estimate is good enough for the 0.1 test
(an EDF of several hundred: τ below about T/500), some 2¹⁴·500 = 8·10⁶ samples, 23 h at 100 Hz:
not a bounded test. allan.yaml's 2 h at 100 Hz holds about 10 such octaves (0.01 s to ~14 s)
and a few noisier ones. So B and K are not resolved at once; run A resolves N and B, run B
resolves N and K, each from one allan.yaml session:

- Run A, N = 3 °/√h, B = 150 °/h (floor 0.664·B = 99.6 °/h), no K, no Q: N/√τ meets the floor at
  τ = (N/0.664B)² h = 3.3 s; N holds 4× the floor's variance up to 0.8 s (its line: 0.01 … 0.64 s)
  and a quarter of it from 13 s (the floor: 20 s … 1300 s). The sim's flicker (Gauss–Markov terms
  from 15.6 ms, sim/physics gyro_model.cpp) is within 1 % of 0.664·B from 0.5 s to 3000 s. The
  counter's own 1-count readout (√3·(1/√12 count)/τ = 65 °/h at 0.01 s) holds 0.13 % of N's
  variance there, the Earth rate's count steps (0.059 °/√h) 0.04 %: N = 3, not 1, keeps both
  out of the N line. This run is killed with SIGKILL mid-record.
- Run B, N = 3 °/√h, K = 3000 °/h/√h, no B: the lines cross at τ = √3·N/K h = 6.2 s; N holds 4×
  K's variance below 3.1 s (0.01 … 2.56 s), K 4× N's above 12.5 s (20 s … 2600 s). These are no
  real gyro's values (a FOG's K is nearer 0.01 °/h/√h, its ±1/2 lines crossing at hours, which a
  record of days resolves); they put the lines where 2 h at 100 Hz can see them.

What run A checks besides the coefficients:
- the kill loses at most the chunk being filled: the record resumes as a new segment (its
  first_sample 0, its chunk numbers from 0) that records what is left of the 2 h, so the
  segments hold 720 000 samples together, and the segment cut by the kill holds only whole
  chunks of 1000 (nothing but committed chunks survives it);
- every segment joins gap-free (each chunk starts where the one before ended);
- the journal's chain, static chunks included, verifies (`gyrocal verify`);
- static.csv: the longest segment, a constant interval of 0.01 s from t_s = 0, no duplicate rows,
  the counts those of the journal's chunks (decoded here). The kill comes after 640 of the 720
  chunks, so the longest segment is the cut one, whose start the procedure fixes in virtual time:
  the sim's noise is a function of its seed and the virtual time, so the realisation analysed is
  the same on every run but for its last chunks (where the kill fell);
- the session's results.json carries the `allan` object `gyrocal allan static.csv` prints;
- the certificate's supplementary page (item 4): pdftotext finds its heading, its plot's axis
  labels and the N and B values as results.json states them (three significant digits, as the
  page writes them), and pdftoppm's rendering of the page has the plot's coloured ink: σ(τ)
  with its bars, and the line of each resolved term and of no other;
- the DCC validates against the PTB schema offline (xmllint with data/dcc's catalog) and carries
  N and B as supplementary results whose values equal results.json's.
Run B checks its N and K, results.json, the certificate's page and the DCC the same way.

usage: allan_test.py BUILD_DIR SOURCE_DIR"""

import colorsys
import json
import math
import os
import re
import sqlite3
import struct
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402

# The sim's noise for each run (the module docstring says where each term dominates).
RUN_A = {"arw_deg_sqrt_h": 3.0, "bias_instability_deg_h": 150.0, "rrw_deg_h_sqrt_h": 0.0,
         "quantization_counts": 0.0}
RUN_B = {"arw_deg_sqrt_h": 3.0, "bias_instability_deg_h": 0.0, "rrw_deg_h_sqrt_h": 3000.0,
         "quantization_counts": 0.0}
# The instrument's nominal K, which the session's Allan analysis takes (gyro.counts_per_deg).
K = 2768
RATE_HZ = 100
SAMPLES = 2 * 3600 * RATE_HZ
CHUNK = 1000
KILL_AFTER = 640  # of 720 chunks: the cut segment stays the longest
# results.json's noise keys, the PDF's and the DCC's English names for them.
TERMS = {"quantization_arcsec": "quantization", "arw_deg_sqrt_h": "angle random walk",
         "bias_instability_deg_h": "bias instability", "rrw_deg_h_sqrt_h": "rate random walk",
         "rate_ramp_deg_h2": "rate ramp"}
UNITS = {"quantization_arcsec": "″", "arw_deg_sqrt_h": "°/√h", "bias_instability_deg_h": "°/h",
         "rrw_deg_h_sqrt_h": "°/h/√h", "rate_ramp_deg_h2": "°/h²"}
HEADING = "Supplementary: Allan-deviation analysis (outside the specification)"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def noisy_station(build, source, noise):
    """A Daemon whose sim gyro has `noise` (sim.gyro.noise) and the nominal K."""
    # A whole 2 h record's static.csv (720 000 rows, 10 MB) is more than the 8 MiB a client may
    # leave unread by default (reply_queue_kib): `gyrocal export` asks for it in pages of
    # 100 000 rows (the results verb's static_from), so the defaults hold here.
    d = Daemon(build, source, speed=0)
    path = os.path.join(d.stations, "sim.yaml")
    with open(path) as f:
        text = f.read()
    anchor = "    compensation: { mode: tracking, latitude_deg: 40.0 }\n"
    check(anchor in text, "config/sim.yaml's gyro block changed: update the test's anchor")
    check("\ngyro:\n" in text, "config/sim.yaml has no top-level gyro: block")
    keys = ", ".join(f"{k}: {v}" for k, v in noise.items())
    text = text.replace(anchor, anchor + f"    noise: {{ {keys} }}\n", 1)
    with open(path, "w") as f:
        f.write(text.replace("\ngyro:\n", f"\ngyro:\n  counts_per_deg: {K}\n", 1))
    return d


def chunks(d, session):
    db = sqlite3.connect(d.database)
    try:
        return db.execute("SELECT segment, chunk, first_sample, samples, rate_hz, counts "
                          "FROM static_chunks WHERE session_id = ? "
                          "ORDER BY record, segment, chunk", (session,)).fetchall()
    finally:
        db.close()


def count_chunks(d, session):
    try:
        db = sqlite3.connect(d.database, timeout=5)
        try:
            return db.execute("SELECT count(*) FROM static_chunks WHERE session_id = ?",
                              (session,)).fetchone()[0]
        finally:
            db.close()
    except sqlite3.OperationalError:
        return 0  # the table is made when the daemon first opens the journal


def wait_finished(d, session, started, bound):
    while True:
        s = d.status(session)
        if s["state"] == "finished":
            return
        check(s["state"] not in ("aborted", "broken"), f"session ended {s['state']}: {s['reason']}")
        if s["prompt"]:
            d.cli("confirm", session, "--operator", "alice")
        check(time.time() - started < bound, f"not finished: {s}")
        time.sleep(0.1)


def check_segments(d, session, before):
    """The kill's checks on the journal's chunks; the segments' counts by segment."""
    rows = chunks(d, session)
    check(rows[:len(before)] == before, "the chunks committed before the kill changed")
    segments = {}
    for segment, chunk, first, n, rate, blob in rows:
        counts = list(struct.unpack(f"<{n}q", blob))
        seg = segments.setdefault(segment, [])
        check(chunk == len(seg) // CHUNK and first == len(seg) and rate == RATE_HZ,
              f"segment {segment} chunk {chunk} starts at {first}, not where the one before "
              f"ended ({len(seg)})")
        seg.extend(counts)
    sizes = {k: len(v) for k, v in segments.items()}
    print(f"segments {sizes}")
    check(sorted(sizes) == [0, 1], f"one kill should leave two segments: {sizes}")
    check(sizes[0] % CHUNK == 0, f"the cut segment holds {sizes[0]} samples, not whole chunks")
    check(sum(sizes.values()) == SAMPLES,
          f"{sum(sizes.values())} samples over the segments, not {SAMPLES}")
    check(sizes[0] > sizes[1], f"the kill came too late for the cut segment to be longest: {sizes}")
    return segments


def check_static_csv(path, longest):
    with open(path) as f:
        lines = f.read().splitlines()
    check(lines[0] == "t_s,gyro_counts", f"static.csv header {lines[0]!r}")
    data = [line.split(",") for line in lines[1:]]
    check(len(data) == len(longest),
          f"static.csv has {len(data)} rows, the longest segment {len(longest)}")
    t = [float(a) for a, _ in data]
    check(len(set(t)) == len(t) and len(set(lines[1:])) == len(lines) - 1,
          "static.csv has duplicate rows")
    for i, ti in enumerate(t):
        check(abs(ti - i / RATE_HZ) <= 1e-9, f"static.csv row {i + 2}: t_s {ti}, not {i / RATE_HZ}")
    check([int(b) for _, b in data] == longest, "static.csv's counts are not the longest segment's")
    print(f"static.csv: {len(data)} rows at 0.01 s, the longest segment's counts")


def check_recovered(a, noise, resolved):
    """`resolved` within U = 2u of the value given; every term given as 0 not resolved."""
    truth = {"quantization_arcsec": 0.0, "arw_deg_sqrt_h": noise["arw_deg_sqrt_h"],
             "bias_instability_deg_h": noise["bias_instability_deg_h"],
             "rrw_deg_h_sqrt_h": noise["rrw_deg_h_sqrt_h"], "rate_ramp_deg_h2": 0.0}
    got, u = a["noise"], a["noise_u"]
    for key, value in truth.items():
        if key not in resolved:
            check(got[key] is None, f"{key} resolved ({got[key]}) but given {value}")
            print(f"{key}: given {value}, not resolved")
            continue
        check(got[key] is not None, f"{key} not resolved: {a}")
        off = abs(got[key] - value)
        print(f"{key}: {got[key]:.5g} (u = {u[key]:.2g}), given {value:.5g}: "
              f"{off / u[key]:.2f} u")
        check(off <= 2 * u[key], f"{key} {got[key]} with U = {2 * u[key]} is not {value}")


def session_allan(d, session, a, keys):
    """The session's results.json `allan` object, which must be gyrocal allan's on static.csv."""
    res = d.json("results", session)
    doc = res.get("results", res)
    if isinstance(doc, str):
        doc = json.loads(doc)
    allan = doc.get("allan")
    check(allan is not None, f"the session's results have no allan object: {sorted(doc)}")
    for key in keys:
        check(abs(allan["noise"][key] - a["noise"][key]) <= 1e-9 * abs(a["noise"][key]),
              f"results.json {key} {allan['noise'][key]} is not gyrocal allan's {a['noise'][key]}")
    print("results.json: the allan object equals gyrocal allan's on static.csv")
    return allan


def page_number(v):
    """The certificate's number(): three significant digits, fixed-point (pdf_page_allan.cpp)."""
    magnitude = math.floor(math.log10(abs(v)))
    return f"{v:.{min(12, max(0, 2 - magnitude))}f}"


def pdf_pages(path):
    info = run(["pdfinfo", path], 60).stdout
    return int(re.search(r"Pages:\s+(\d+)", info).group(1))


def pdf_text(path, page):
    out = run(["pdftotext", "-layout", "-f", str(page), "-l", str(page), path, "-"], 60).stdout
    return " ".join(out.split())


def check_certificate(pdf, allan, keys):
    page = next((p for p in range(1, pdf_pages(pdf) + 1) if HEADING in pdf_text(pdf, p)), None)
    check(page is not None, f"no page of {pdf} has the heading {HEADING!r}")
    text = pdf_text(pdf, page)
    bare = text.replace(" ", "")  # pdftotext spaces the axis labels as it pleases
    for label in ("τ/s", "σ(τ)/(°/h)", "σ(τ),68%", "outsidethespecification"):
        check(label in bare, f"the Allan page has no {label!r}: {text[:600]}")
    for key in keys:
        v, u = allan["noise"][key], allan["noise_u"][key]
        # The row's value and u, each with its unit (a wrapped name splits the row's text).
        for figure in (page_number(v), page_number(u)):
            check(f" {figure} {UNITS[key]} " in text,
                  f"the Allan page has no {figure} {UNITS[key]} ({key}): {text}")
    # The plot is drawn by cairo as vector paths: render the page and count its coloured ink
    # by hue (antialiasing blends a colour with the white, which keeps its hue). The rest of the
    # certificate is black on white; the plot draws σ(τ) and its bars blue (0, 0.27, 0.60), the
    # N line red (0.80, 0.20, 0.10), B green (0.10, 0.55, 0.20), K orange (0.90, 0.55, 0)
    # (pdf_page_allan.cpp): hues 0.59, 0.02, 0.37, 0.10.
    out = tempfile.mkdtemp(prefix="allan-page-")
    run(["pdftoppm", "-f", str(page), "-l", str(page), "-r", "50", pdf,
         os.path.join(out, "p")], 60)
    name = next(n for n in os.listdir(out) if n.endswith(".ppm"))
    with open(os.path.join(out, name), "rb") as f:
        raw = f.read()
    header = re.match(rb"P6\s+(\d+)\s+(\d+)\s+255\s", raw)
    px = raw[header.end():]
    check(len(px) == 3 * int(header.group(1)) * int(header.group(2)), "pdftoppm's page is not RGB")
    hues = {"σ(τ)": (0.56, 0.63), "arw_deg_sqrt_h": (0.0, 0.05),
            "bias_instability_deg_h": (0.30, 0.45), "rrw_deg_h_sqrt_h": (0.07, 0.14)}
    ink = dict.fromkeys(hues, 0)
    for i in range(0, len(px), 3):
        h, sat, _ = colorsys.rgb_to_hsv(px[i] / 255, px[i + 1] / 255, px[i + 2] / 255)
        if sat > 0.4:
            for what, (lo, hi) in hues.items():
                ink[what] += lo <= h <= hi
    print(f"certificate page {page}: the heading, the axes, the values; the plot's ink at "
          f"50 dpi: {ink} pixels")
    check(ink["σ(τ)"] >= 50, f"page {page} has {ink['σ(τ)']} blue pixels: no σ(τ) plotted")
    for key in keys:
        check(ink[key] >= 30, f"page {page} has {ink[key]} pixels of {key}'s line: not drawn")
    for key in set(hues) - set(keys) - {"σ(τ)"}:
        check(ink[key] < 30, f"page {page} has {ink[key]} pixels of {key}'s line, not resolved")


def check_dcc(source, xml, allan, keys):
    env = dict(os.environ, XML_CATALOG_FILES=os.path.join(source, "data", "dcc", "catalog.xml"))
    r = subprocess.run(["xmllint", "--nonet", "--noout", "--schema",
                        os.path.join(source, "data", "dcc", "dcc.xsd"), xml],
                       capture_output=True, text=True, env=env, timeout=120)
    check(r.returncode == 0, f"{xml} does not validate: {r.stdout}{r.stderr}")
    with open(xml, encoding="utf-8") as f:
        text = f.read()
    results = re.findall(r"<dcc:result\b.*?</dcc:result>", text, re.S)
    for key in keys:
        name = f"{TERMS[key]} (Allan deviation)"
        mine = [x for x in results if name in x]
        check(len(mine) == 1, f"the DCC has {len(mine)} results named {name!r}")
        check("supplementary item, outside the specification" in mine[0],
              f"the DCC's {name} is not declared supplementary")
        value = re.search(r"<si:value>([^<]+)</si:value>", mine[0])
        check(value is not None, f"the DCC's {name} has no si:value")
        v = allan["noise"][key]
        check(abs(float(value.group(1)) - v) <= 1e-6 * abs(v),
              f"the DCC's {name} is {value.group(1)}, results.json {v}")
    print("certificate.xml validates; its supplementary results equal results.json's")


def run_a(build, source, started):
    d = noisy_station(build, source, RUN_A)
    try:
        d.start()
        session = d.start_session("supplementary/allan")
        deadline = time.time() + 120
        while count_chunks(d, session) < KILL_AFTER:
            s = d.status(session)
            if s["prompt"]:
                d.cli("confirm", session, "--operator", "alice")
            check(s["state"] not in ("finished", "aborted", "broken"),
                  f"session {s['state']} before the kill: {s['reason']}")
            check(time.time() < deadline, f"the record did not get going: {s}")
            time.sleep(0.01)
        d.kill9()
        before = chunks(d, session)
        print(f"run A: killed with {len(before)} chunks committed")
        d.start()
        wait_finished(d, session, started, 240)
        segments = check_segments(d, session, before)
        d.cli("verify", session)
        out = tempfile.mkdtemp(prefix="allan-export-")
        d.cli("export", session, "--out", out)
        csv = os.path.join(out, "static.csv")
        check_static_csv(csv, max(segments.values(), key=len))
        a = json.loads(d.cli("allan", csv, "--counts-per-deg", str(K), "--json").stdout)
        keys = ("arw_deg_sqrt_h", "bias_instability_deg_h")
        check_recovered(a, RUN_A, keys)
        allan = session_allan(d, session, a, keys)
        check_certificate(os.path.join(out, "certificate.pdf"), allan, keys)
        check_dcc(source, os.path.join(out, "certificate.xml"), allan, keys)
    finally:
        d.close()


def run_b(build, source, started):
    d = noisy_station(build, source, RUN_B)
    try:
        d.start()
        session = d.start_session("supplementary/allan")
        wait_finished(d, session, started, 240)
        out = tempfile.mkdtemp(prefix="allan-export-")
        d.cli("export", session, "--out", out)
        csv = os.path.join(out, "static.csv")
        a = json.loads(d.cli("allan", csv, "--counts-per-deg", str(K), "--json").stdout)
        check(len(a["tau_s"]) == 19, f"run B: {len(a['tau_s'])} τ, not 19 (m = 1 … 2¹⁸)")
        keys = ("arw_deg_sqrt_h", "rrw_deg_h_sqrt_h")
        print("run B (uninterrupted):")
        check_recovered(a, RUN_B, keys)
        allan = session_allan(d, session, a, keys)
        check_certificate(os.path.join(out, "certificate.pdf"), allan, keys)
        check_dcc(source, os.path.join(out, "certificate.xml"), allan, keys)
    finally:
        d.close()


def main():
    build, source = sys.argv[1], sys.argv[2]
    started = time.time()
    run_a(build, source, started)
    run_b(build, source, started)
    print(f"{time.time() - started:.1f} s wall")


if __name__ == "__main__":
    main()
