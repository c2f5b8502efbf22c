"""Issue 27 items 1 and 5: a simulated station with sim.gyro.noise runs
procedures/supplementary/allan.yaml (7.3's warm-up of 1 h, then 2 h of the gyro's counts at
100 Hz, 720 000 samples) through gyrocald in virtual time, is killed with SIGKILL mid-record
and restarted, and finishes.

What it checks:
- the kill loses at most the chunk being filled: the record resumes as a new segment (its
  first_sample 0, its chunk numbers from 0) that records what is left of the 2 h, so the
  segments hold 720 000 samples together, and the segment cut by the kill holds only whole
  chunks of 1000 (nothing but committed chunks survives it);
- every segment joins gap-free (each chunk starts where the one before ended);
- the journal's chain, static chunks included, verifies (`gyrocal verify`);
- `gyrocal allan static.csv --json` (the `allan` branch's analysis) reports Q and N within twice
  their stated uncertainty of what the sim was given: Q = q/√12 counts (and the counter's own
  1-count readout, √(q² + 1)/√12 in all), N as given; a term it does not resolve (K here: its
  slope rules need more of the +1/2 line than 4800 s give) is reported, not checked;: the longest segment, a constant interval of 0.01 s from
  t_s = 0, no duplicate rows, the counts those of the journal's chunks (decoded here);

usage: allan_test.py BUILD_DIR SOURCE_DIR"""

import json
import math
import os
import sqlite3
import struct
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon  # noqa: E402

# Terms the slope method can tell apart in a 4800 s segment: quantization up to ~0.1 s, ARW to
# ~300 s, RRW beyond. N = 1 °/√h stands well above the pseudo-ARW of the integer counter's
# steps at the Earth rate (δ·√(steps/s) = 0.059 °/√h, found with smaller N), and no flicker (B =
# 0), whose floor would hide between them.
ARW, RRW, Q_COUNTS = 1.0, 20.0, 50.0
NOISE = (f"    noise: {{ arw_deg_sqrt_h: {ARW}, bias_instability_deg_h: 0, "
         f"rrw_deg_h_sqrt_h: {RRW}, quantization_counts: {Q_COUNTS} }}\n")
# The instrument's nominal K, which the session's Allan analysis takes (gyro.counts_per_deg).
K_NOMINAL = "  counts_per_deg: 2768\n"
RATE_HZ = 100
SAMPLES = 2 * 3600 * RATE_HZ
CHUNK = 1000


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


def main():
    build, source = sys.argv[1], sys.argv[2]
    started = time.time()
    d = Daemon(build, source, speed=0)
    # The noise under the sim's gyro: keys of its own gyro: block, after its compensation.
    path = os.path.join(d.stations, "sim.yaml")
    with open(path) as f:
        text = f.read()
    anchor = "    compensation: { mode: tracking, latitude_deg: 40.0 }\n"
    if anchor not in text:
        raise AssertionError("config/sim.yaml's gyro block changed: update the test's anchor")
    with open(path, "w") as f:
        text = text.replace(anchor, anchor + NOISE, 1)
        if "\ngyro:\n" not in text:
            raise AssertionError("config/sim.yaml has no top-level gyro: block")
        f.write(text.replace("\ngyro:\n", "\ngyro:\n" + K_NOMINAL, 1))
    try:
        d.start()
        session = d.start_session("supplementary/allan")
        # Mid-record: a third of the 720 chunks committed.
        deadline = time.time() + 120
        while count_chunks(d, session) < 240:
            s = d.status(session)
            if s["prompt"]:
                d.cli("confirm", session, "--operator", "alice")
            if s["state"] in ("finished", "aborted", "broken"):
                raise AssertionError(f"session {s['state']} before the kill: {s['reason']}")
            if time.time() > deadline:
                raise AssertionError(f"the record did not get going: {s}")
            time.sleep(0.01)
        d.kill9()
        before = chunks(d, session)
        print(f"killed with {len(before)} chunks committed")
        d.start()
        while True:
            s = d.status(session)
            if s["state"] == "finished":
                break
            if s["state"] in ("aborted", "broken"):
                raise AssertionError(f"session ended {s['state']}: {s['reason']}")
            if s["prompt"]:
                d.cli("confirm", session, "--operator", "alice")
            if time.time() - started > 240:
                raise AssertionError(f"not finished: {s}")
            time.sleep(0.1)

        rows = chunks(d, session)
        if rows[:len(before)] != before:
            raise AssertionError("the chunks committed before the kill changed")
        segments = {}
        for segment, chunk, first, n, rate, blob in rows:
            counts = list(struct.unpack(f"<{n}q", blob))
            seg = segments.setdefault(segment, [])
            if chunk != len(seg) // CHUNK or first != len(seg) or rate != RATE_HZ:
                raise AssertionError(f"segment {segment} chunk {chunk} starts at {first}, "
                                     f"not where the one before ended ({len(seg)})")
            seg.extend(counts)
        sizes = {k: len(v) for k, v in segments.items()}
        print(f"segments {sizes}")
        if sorted(sizes) != [0, 1]:
            raise AssertionError(f"one kill should leave two segments: {sizes}")
        if sizes[0] % CHUNK != 0:
            raise AssertionError(f"the cut segment holds {sizes[0]} samples, not whole chunks")
        if sum(sizes.values()) != SAMPLES:
            raise AssertionError(f"{sum(sizes.values())} samples over the segments, "
                                 f"not {SAMPLES}")

        d.cli("verify", session)

        out = tempfile.mkdtemp(prefix="allan-export-")
        d.cli("export", session, "--out", out)
        with open(os.path.join(out, "static.csv")) as f:
            lines = f.read().splitlines()
        if lines[0] != "t_s,gyro_counts":
            raise AssertionError(f"static.csv header {lines[0]!r}")
        data = [line.split(",") for line in lines[1:]]
        longest = max(segments.values(), key=len)
        if len(data) != len(longest):
            raise AssertionError(f"static.csv has {len(data)} rows, the longest segment "
                                 f"{len(longest)}")
        t = [float(a) for a, _ in data]
        c = [int(b) for _, b in data]
        if len(set(t)) != len(t) or len(set(lines[1:])) != len(lines) - 1:
            raise AssertionError("static.csv has duplicate rows")
        for i, ti in enumerate(t):
            if abs(ti - i / RATE_HZ) > 1e-9:
                raise AssertionError(f"static.csv row {i + 2}: t_s {ti}, not {i / RATE_HZ}")
        if c != longest:
            raise AssertionError("static.csv's counts are not the longest segment's")
        print(f"static.csv: {len(data)} rows at 0.01 s, the longest segment's counts")

        r = d.cli("allan", os.path.join(out, "static.csv"), "--counts-per-deg", "2768", "--json")
        a = json.loads(r.stdout)
        noise, u = a["noise"], a["noise_u"]
        truth = {"quantization_arcsec": math.sqrt(Q_COUNTS ** 2 + 1) / math.sqrt(12) / 2768 * 3600,
                 "arw_deg_sqrt_h": ARW, "bias_instability_deg_h": 0.0, "rrw_deg_h_sqrt_h": RRW}
        for key in ("quantization_arcsec", "arw_deg_sqrt_h"):
            if noise[key] is None:
                raise AssertionError(f"{key} not resolved: {a}")
        for key, value in truth.items():
            if noise[key] is None:
                print(f"{key}: given {value}, not resolved")
                continue
            off = abs(noise[key] - value)
            print(f"{key}: {noise[key]:.5g} (u = {u[key]:.2g}), given {value:.5g}: "
                  f"{off / u[key]:.2f} u")
            if off > 2 * u[key]:
                raise AssertionError(f"{key} {noise[key]} ± {u[key]} is not {value}")
        # The session's own results state the same analysis of the same record: its results.json
        # carries the `allan` object gyrocal allan printed, and the certificate its page.
        res = d.json("results", session)
        doc = res.get("results", res)
        if isinstance(doc, str):
            doc = json.loads(doc)
        allan = doc.get("allan")
        if allan is None:
            raise AssertionError(f"the session's results have no allan object: {sorted(doc)}")
        for key in ("quantization_arcsec", "arw_deg_sqrt_h"):
            if abs(allan["noise"][key] - noise[key]) > 1e-9 * abs(noise[key]):
                raise AssertionError(f"results.json {key} {allan['noise'][key]} is not "
                                     f"gyrocal allan's {noise[key]}")
        print("results.json: the allan object equals gyrocal allan's on static.csv")
        print(f"{time.time() - started:.1f} s wall")
    finally:
        d.close()


if __name__ == "__main__":
    main()
