"""Kill test (issue "gyrocald"): `kill -9` the daemon at random moments of a full simulated
clause 7 campaign, at least 10 times, restarting it each time. The session must complete with
every reading present exactly once, and a certificate identical, byte for byte, to an
uninterrupted `gyrocal run` of the same seed.

Why the readings can be identical: the station file sets `sim.run_scoped: true`, so at the
start and the end of every run the simulated table and gyro are powered up afresh, seeded from
`sim.seed` and the run's key, with their own time origin (SimStation::begin_run). A reading
then depends only on its run's key and on the time since the run began, never on what came
before. The laboratory (temperature, humidity) runs on absolute station time, and a resumed
session moves its virtual clock to the station time the last committed run ended at
(runner::StartAt), so the conditions on the certificate are the same too.

usage: kill_test.py BUILD_DIR SOURCE_DIR [KILLS]"""

import os
import random
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon  # noqa: E402


def main():
    build, source = sys.argv[1], sys.argv[2]
    kills = int(sys.argv[3]) if len(sys.argv) > 3 else 10
    seed = int(os.environ.get("GYROCAL_KILL_SEED", "20261213"))
    rng = random.Random(seed)
    print(f"kill moments drawn with seed {seed}")
    # 26 444 s of station time at 1500x: about 18 s of wall time uninterrupted.
    d = Daemon(build, source, station_extra="  run_scoped: true\n", speed=1500)
    try:
        d.start()
        session = d.start_session("clause7/full")
        total = 249  # readings of full.yaml (gyrocal validate)
        # Kill moments spread over the whole campaign: after a drawn number of committed
        # readings, then a drawn delay (so some land mid-run, some mid-commit, some between).
        targets = sorted(rng.sample(range(1, total - 5), kills))
        for done, target in enumerate(targets, start=1):
            deadline = time.time() + 120
            while len(d.readings(session)) < target:
                s = d.status(session)
                if s["prompt"]:  # "Mount the instrument" comes back whenever run 1 is redone
                    d.cli("confirm", session, "--operator", "alice")
                if s["state"] == "finished":
                    raise AssertionError(f"the campaign finished after only {done - 1} kills")
                if time.time() > deadline:
                    raise AssertionError(f"no progress to {target} readings: {s}")
                time.sleep(0.02)
            time.sleep(rng.uniform(0.0, 0.3))
            before = len(d.readings(session))
            d.kill9()
            print(f"kill {done}: {before} readings committed")
            d.start()
        while True:
            s = d.status(session)
            if s["state"] == "finished":
                break
            if s["state"] in ("aborted", "broken"):
                raise AssertionError(f"session ended {s['state']}: {s['reason']}")
            if s["prompt"]:
                d.cli("confirm", session, "--operator", "alice")
            time.sleep(0.1)
        rows = d.readings(session)
        indices = [r[0] for r in rows]
        if indices != list(range(total)):
            missing = sorted(set(range(total)) - set(indices))
            raise AssertionError(f"readings {len(indices)}, missing {missing[:10]}")
        out = tempfile.mkdtemp(prefix="kill-export-")
        d.cli("export", session, "--out", out)
        created = d.json("show", session)["session"]["created_at"][:10]
        ref = tempfile.mkdtemp(prefix="kill-reference-")
        d.reference_run("clause7/full.yaml", session, created, ref)
        with open(os.path.join(out, "certificate.pdf"), "rb") as a, \
                open(os.path.join(ref, "certificate.pdf"), "rb") as b:
            da, db = a.read(), b.read()
        with open(os.path.join(out, "raw.csv")) as a, open(os.path.join(ref, "raw.csv")) as b:
            if a.read() != b.read():
                raise AssertionError("raw.csv differs from the uninterrupted run's")
        if da != db:
            raise AssertionError(f"certificates differ ({len(da)} and {len(db)} bytes)")
        events = d.events(session)
        resumes = [e for e in events if e["kind"] == "resume" and "restarted" in e["reason"]]
        if len(resumes) < kills:
            raise AssertionError(f"{len(resumes)} restart resumes recorded for {kills} kills")
        print(f"{kills} kills: {total} readings exactly once; certificate identical "
              f"({len(da)} bytes)")
    finally:
        d.close()


if __name__ == "__main__":
    main()
