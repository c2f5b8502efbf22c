"""The record is enough (issue 30 items 4, 10 and 11): a session's procedure is compiled again from
the journal's copy of every file its compile read, never from the procedures folder, and
`gyrocal reanalyse` makes a session's results and draft certificate again from its record.

  snapshot    a finished session whose procedure files (the top file and its include) were edited
              and then deleted is reanalysed (its draft byte for byte the one made at its end)
              and issued (its DCC's measurement results those of the draft); the procedure's
              SHA-256 it records is the one worked out here over the files as written
  incomplete  a session broken with a run not taken is refused by reanalyse, which names the run
  disk_full   a session broken by a full disk while its results were stored is finished by
              `gyrocal reanalyse` once there is space: its certificate and raw.csv are those of an
              undisturbed `gyrocal run` of the same procedure, seed and identity; a disk that
              fills between two runs pauses the session, and after resume it never says more
              readings committed than the procedure takes

usage: records_test.py BUILD_DIR SOURCE_DIR CHECK"""

import errno
import hashlib
import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import PROMPT_LAST, Daemon, run  # noqa: E402


def check(cond, what):
    if not cond:
        raise AssertionError(what)


# Two K runs in an include one folder down, so the snapshot must keep both files and where the
# include is relative to the top file.
TOP = """\
procedure: snap-top
spec_clause: "7.1"
title: Two K runs through an include
requires: { axis: up }
steps:
  - include: parts/k-two.yaml
analysis:
  items: [K]
"""
PART = """\
procedure: k-two
spec_clause: "7.1"
title: Two K runs
requires: { axis: up }
steps:
  - for_each:
      var: stop
      values: [60 deg, 120 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - settle: 2 s
        - sample: { item: K, point: $stop, average: 1 s }
"""

# A prompt between the two runs: where the daemon is killed, or the disk fills.
PROMPT_MIDDLE = """\
procedure: prompt-middle
spec_clause: "7.1"
title: A K run, a prompt, a K run
requires: { axis: up }
steps:
  - for_each:
      var: stop
      values: [60 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - settle: 2 s
        - sample: { item: K, point: $stop, average: 1 s }
  - prompt: "the first run is done; confirm for the second"
  - for_each:
      var: stop
      values: [120 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - settle: 2 s
        - sample: { item: K, point: $stop, average: 1 s }
analysis:
  items: [K]
"""



def read(path, mode="rb"):
    with open(path, mode) as f:
        return f.read()


def measurement_results(xml):
    m = re.search(r"<dcc:measurementResults>.*</dcc:measurementResults>", xml, re.S)
    check(m is not None, "no dcc:measurementResults in the DCC")
    return m.group(0)


def journal_state(d, session):
    db = sqlite3.connect(f"file:{d.database}?mode=ro", uri=True)
    try:
        return db.execute("SELECT state FROM sessions WHERE id = ?", (session,)).fetchone()[0]
    finally:
        db.close()


def test_snapshot(build, source):
    lab = os.path.join(source, "config", "laboratory.yaml")
    d = Daemon(build, source, extra_procedures={"snap/top.yaml": TOP,
                                                "snap/parts/k-two.yaml": PART},
               extra_config=f"laboratory: {lab}\n")
    out = tempfile.mkdtemp(prefix="records-snapshot-")
    try:
        d.start()
        session = d.start_session("snap/top")
        d.cli("watch", session, timeout=120)
        check(d.status(session)["state"] == "finished", "the session did not finish")
        d.cli("export", session, "--out", os.path.join(out, "end"))
        results = json.loads(read(os.path.join(out, "end", "results.json"), "r"))
        # The procedure's hash over its files as written here, top file then include.
        want = hashlib.sha256((TOP + PART).encode()).hexdigest()
        got = results["session"]["procedure"]["sha256"]
        check(got == want, f"procedure sha256 {got}, the files' {want}")

        # The laboratory improves the procedure, then removes it: the folder says nothing now.
        folder = os.path.join(d.procedures, "snap")
        for rel in ("top.yaml", "parts/k-two.yaml"):
            with open(os.path.join(folder, rel), "a") as f:
                f.write("# improved next week\n")
        shutil.rmtree(folder)

        r = d.cli("reanalyse", session, "--operator", "alice")
        check("reanalysed" in r.stdout, f"reanalyse said {r.stdout!r}")
        check(d.status(session)["state"] == "finished", "reanalysed session not finished")
        d.cli("export", session, "--out", os.path.join(out, "again"))
        for name in ("certificate.pdf", "certificate.xml", "raw.csv"):
            a = read(os.path.join(out, "end", name))
            b = read(os.path.join(out, "again", name))
            check(a == b, f"{name} made again from the journal differs ({len(a)}, {len(b)} bytes)")
        events = d.events(session, "reanalyse")
        check(len(events) == 1 and "by alice" in events[0]["reason"], f"events: {events}")

        r = d.cli("issue", session, "--signatory", "Li Wei")
        number = r.stdout.strip()
        check(number.startswith("GC-"), f"issue printed {r.stdout!r}")
        d.cli("export", session, "--out", os.path.join(out, "issued"))
        draft_xml = read(os.path.join(out, "end", "certificate.xml"), "r")
        issued_xml = read(os.path.join(out, "issued", "certificate.xml"), "r")
        check(number in issued_xml and number not in draft_xml, "the number is not the issue's")
        check(measurement_results(draft_xml) == measurement_results(issued_xml),
              "the issued certificate's results are not the draft's")
        r = d.cli("verify", session)
        check("intact" in r.stdout, f"verify: {r.stdout}{r.stderr}")
        print(f"snapshot: files edited and deleted; reanalysed byte-identical, issued {number} "
              f"with the draft's results; procedure sha256 {want[:12]}… as written")
    finally:
        d.close()
        shutil.rmtree(out, ignore_errors=True)


def test_incomplete(build, source):
    d = Daemon(build, source, extra_procedures={"test/prompt-middle.yaml": PROMPT_MIDDLE})
    try:
        d.start()
        session = d.start_session("test/prompt-middle")
        d.wait_for(session, lambda s: s["prompt"] is not None, "the middle prompt", 60)
        d.kill9()
        # The station gone: the restart cannot resume the session and marks it broken.
        moved = os.path.join(d.dir, "sim.yaml.away")
        os.rename(os.path.join(d.stations, "sim.yaml"), moved)
        d.start()
        deadline = time.time() + 20
        while journal_state(d, session) != "broken":
            check(time.time() < deadline, f"not broken: {journal_state(d, session)}")
            time.sleep(0.1)
        r = d.cli("reanalyse", session, "--operator", "alice", check=False)
        check(r.returncode != 0, f"reanalyse of an incomplete session exited 0: {r.stdout}")
        check("incomplete" in r.stderr and "1 of 2 runs are not committed" in r.stderr
              and "stop=120" in r.stderr, f"the refusal does not name the run: {r.stderr}")
        check(journal_state(d, session) == "broken", "the refused session changed state")
        print(f"incomplete: refused: {r.stderr.strip()[:160]}")
    finally:
        d.close()


def truncate_wal(d):
    # The WAL reuses its own pages after a checkpoint, so a write that fits in them needs no
    # new space: emptied first, the results' write must grow it on the full disk.
    db = sqlite3.connect(d.database, timeout=10)
    try:
        db.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchone()
    finally:
        db.close()


def fill(path):
    # Unbuffered: a buffered file would raise ENOSPC again on close, flushing what did not fit.
    # Smaller and smaller writes, to the last byte free.
    with open(path, "wb", buffering=0) as f:
        for size in (65536, 4096, 1):
            try:
                while True:
                    f.write(b"\0" * size)
            except OSError as e:
                check(e.errno == errno.ENOSPC, f"filling the disk: {e}")


def on_tmpfs(d):
    return d.journal_on_tmpfs()  # daemon_harness.py: shared with hostile_test.py


def test_disk_full(build, source):
    d = Daemon(build, source, extra_procedures={"test/prompt-last.yaml": PROMPT_LAST,
                                                "test/prompt-middle.yaml": PROMPT_MIDDLE})
    mount = on_tmpfs(d)
    if mount is None:
        print("disk full: SKIP (cannot mount a tmpfs here)")
        d.close()
        return
    filler = os.path.join(mount, "filler")
    ref = tempfile.mkdtemp(prefix="records-reference-")
    out = tempfile.mkdtemp(prefix="records-export-")
    try:
        d.start()
        # Broken at its results: every reading kept, nothing analysed.
        session = d.start_session("test/prompt-last")
        d.wait_for(session, lambda s: s["prompt"] is not None, "the last prompt", 60)
        truncate_wal(d)
        fill(filler)
        d.cli("confirm", session)
        s = d.wait_for(session, lambda s: s["state"] != "running", "the session's end", 30)
        check(s["state"] == "broken", f"the session ended {s['state']} on a full disk")
        time.sleep(1.5)  # the daemon reaps the ended thread
        deadline = time.time() + 30
        r = d.cli("reanalyse", session, "--operator", "alice", check=False)
        check(r.returncode != 0, "reanalysed while the disk is full")
        os.remove(filler)
        while journal_state(d, session) != "broken":
            check(time.time() < deadline, f"never recorded broken: {d.log_text()}")
            time.sleep(0.2)
        r = d.cli("reanalyse", session, "--operator", "alice")
        check(d.status(session)["state"] == "finished", "not finished after reanalyse")
        check(journal_state(d, session) == "finished", "the journal does not say finished")
        d.cli("export", session, "--out", out)
        created = d.json("show", session)["session"]["created_at"][:10]
        r = run([d.gyrocal(), "run", "--station", os.path.join(d.stations, "sim.yaml"),
                 "--procedure", os.path.join(d.procedures, "test", "prompt-last.yaml"),
                 "--out", ref, "--session-id", session, "--date", created,
                 "--instrument-model", "FOG-1", "--instrument-serial", "SN42",
                 "--operator", "alice", "--plugins", os.path.join(build, "plugins"), "--yes",
                 "--record-key",
                 os.path.join(os.path.dirname(d.database), "station-key.pem.pub")], 300)
        check(r.returncode == 0, f"gyrocal run failed: {r.stderr}")
        for name in ("raw.csv", "certificate.pdf"):
            a, b = read(os.path.join(out, name)), read(os.path.join(ref, name))
            check(a == b, f"{name} differs from the undisturbed run's ({len(a)}, {len(b)} bytes)")
        print(f"disk full at the results: finished by reanalyse, certificate identical to the "
              f"undisturbed run's ({len(read(os.path.join(out, 'certificate.pdf')))} bytes)")

        # Full between two runs: the second cannot be journalled, the session pauses; with
        # space again it resumes, and the count never passes the total.
        session = d.start_session("test/prompt-middle")
        d.wait_for(session, lambda s: s["prompt"] is not None, "the middle prompt", 60)
        truncate_wal(d)
        fill(filler)
        d.cli("confirm", session, check=False)
        s = d.wait_for(session, lambda s: s["state"] in ("paused", "broken"), "the fault", 60)
        os.remove(filler)
        if s["state"] == "paused":
            d.cli("resume", session)
        worst = 0
        deadline = time.time() + 120
        while True:
            s = d.status(session)
            worst = max(worst, s["readings"]["committed"] - s["readings"]["total"])
            if s["state"] in ("finished", "broken", "aborted"):
                break
            if s["prompt"]:
                d.cli("confirm", session, check=False)
            check(time.time() < deadline, f"never ended: {s}")
            time.sleep(0.02)
        if s["state"] == "broken":
            d.cli("reanalyse", session, "--operator", "alice")
            s = d.status(session)
        check(worst <= 0 and s["readings"]["committed"] <= s["readings"]["total"],
              f"committed passed the total by {worst}: {s['readings']}")
        check(s["state"] == "finished", f"ended {s['state']}: {s.get('reason')}")
        print(f"disk full between runs: {s['readings']['committed']} of "
              f"{s['readings']['total']} committed, never more")
    finally:
        if d.proc is not None and d.proc.poll() is None:
            d.proc.kill()
            d.proc.wait(timeout=10)
        subprocess.run(["umount", "-l", mount], capture_output=True)
        d.close()
        shutil.rmtree(ref, ignore_errors=True)
        shutil.rmtree(out, ignore_errors=True)


def journal_uuid(path):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return db.execute("SELECT uuid FROM journal_identity").fetchone()[0]
    finally:
        db.close()


def test_identity(build, source):
    d = Daemon(build, source)
    other = Daemon(build, source)
    try:
        d.start()
        session = d.start_session("clause7/k-scale-factor")
        d.cli("abort", session)
        check(d.term() == 0, "gyrocald did not stop cleanly")
        kept = read(d.database + ".id", "r").strip()
        first = journal_uuid(d.database)
        check(re.fullmatch(r"[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}",
                           first) is not None, f"not a version 4 UUID: {first}")
        check(kept == first, f"{d.database}.id holds {kept}, the journal {first}")

        # Deleted: refused before a new empty file is made, naming the way out.
        for suffix in ("", "-wal", "-shm"):
            if os.path.exists(d.database + suffix):
                os.remove(d.database + suffix)
        r = run([d.gyrocald(), "--config", d.config], 30)
        check(r.returncode == 1, f"gyrocald came up on a vanished journal ({r.returncode})")
        check("is missing" in r.stderr + r.stdout and "--new-journal" in r.stderr + r.stdout,
              f"the refusal: {r.stderr}{r.stdout}")
        check(not os.path.exists(d.database), "the refused start made an empty journal")

        # Replaced by another station's journal: refused too.
        other.start()
        check(other.term() == 0, "the other gyrocald did not stop cleanly")
        shutil.copy(other.database, d.database)
        r = run([d.gyrocald(), "--config", d.config], 30)
        check(r.returncode == 1 and "the file was replaced" in r.stderr + r.stdout,
              f"gyrocald on another journal: {r.returncode} {r.stderr}{r.stdout}")

        # Told: it comes up on it and keeps the new identity.
        d.start(args=["--new-journal"])
        check(d.json("list")["sessions"] == [], "the new journal is not empty")
        check(d.term() == 0, "gyrocald did not stop cleanly")
        now = read(d.database + ".id", "r").strip()
        check(now == journal_uuid(other.database) and now != first, f"identity now {now}")
        d.start()  # the same journal again: no flag needed
        print(f"identity: vanished and replaced journals refused; --new-journal records {now}")
    finally:
        d.close()
        other.close()


CHECKS = {"snapshot": test_snapshot, "incomplete": test_incomplete, "disk_full": test_disk_full,
          "identity": test_identity}

if __name__ == "__main__":
    CHECKS[sys.argv[3]](sys.argv[1], sys.argv[2])
