"""One daemon per journal: a second gyrocald on the same configuration exits 1 saying another
one has the journal, and leaves the first one's running session alone (no resume recorded,
its run not discarded, it goes on and finishes).

usage: single_instance_test.py BUILD_DIR SOURCE_DIR"""

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, run  # noqa: E402


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def main():
    # k-scale-factor: 6 runs, about 420 s of station time; at 100x about 4 s.
    d = Daemon(sys.argv[1], sys.argv[2], speed=100)
    try:
        d.start()
        session = d.start_session("clause7/k-scale-factor")
        d.wait_for(session, lambda s: s["run"]["index"] is not None, "the first run", 20)
        second = run([d.gyrocald(), "--config", d.config], 30)
        check(second.returncode == 1, f"the second daemon exited {second.returncode}")
        check("another gyrocald" in second.stderr, f"its message: {second.stderr[-500:]}")
        check(d.proc.poll() is None, "the first daemon is still up")
        d.wait_for(session, lambda s: s["state"] == "finished", "the session to finish", 60)
        resumes = [e for e in d.events(session) if e["kind"] == "resume"]
        check(resumes == [], f"the second daemon touched the session: {resumes}")
        indices = [r[0] for r in d.readings(session)]
        check(indices == list(range(6)), f"readings {indices}")
        print("a second daemon refused; the first one's session finished untouched")
    finally:
        d.close()


if __name__ == "__main__":
    main()
