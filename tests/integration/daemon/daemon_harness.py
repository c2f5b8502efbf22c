"""A gyrocald on a temporary station folder, driven through the gyrocal CLI, for the daemon's
integration tests. Every wait is bounded; every process is stopped at the end.

Under a sanitizer (scripts/test --sanitize) the daemon's log is where its reports land, and the
log lives in a temporary folder deleted at the end: so close() stops the daemon with SIGTERM
(LeakSanitizer reports only on a normal exit), prints the log to stderr when the test failed
or the log holds a report, and then fails the test on a report. The CLI's stderr is checked
the same way. GYROCAL_TEST_TIME_SCALE (ctest sets it in a sanitizer's build folder) stretches
every wait."""

import json
import os
import re
import shutil
import signal
import socket
import sqlite3
import subprocess
import tempfile
import sys
import time

# The first line of each sanitizer's report (ASan, UBSan, TSan, LSan).
SANITIZER_MARKERS = ("ERROR: AddressSanitizer", "runtime error:", "WARNING: ThreadSanitizer",
                     "ERROR: LeakSanitizer")
TIME_SCALE = float(os.environ.get("GYROCAL_TEST_TIME_SCALE", "1"))


def scaled(seconds):
    """A wait bound for the real clock, stretched for a slow (sanitized) build."""
    return seconds * TIME_SCALE


def sanitizer_report(text):
    """The first marker of a sanitizer report found in `text`, or None."""
    return next((m for m in SANITIZER_MARKERS if m in text), None)


def check_no_sanitizer_report(what, text):
    marker = sanitizer_report(text)
    if marker:
        sys.stderr.write(f"--- {what} ---\n{text}\n--- end of {what} ---\n")
        raise AssertionError(f"{what}: sanitizer report ({marker})")


def status_kib(pid, key):
    """A "Key:   1234 kB" line of /proc/PID/status, in KiB."""
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    raise RuntimeError(f"/proc/{pid}/status has no {key}")


def run(args, timeout):
    """subprocess.run of one of our programs, output captured; its stderr must hold no
    sanitizer report, whatever its exit code."""
    r = subprocess.run(args, capture_output=True, text=True, timeout=scaled(timeout))
    check_no_sanitizer_report(f"{os.path.basename(args[0])} stderr", r.stderr)
    return r


class Daemon:
    def __init__(self, build, source, station_extra="", speed=0.0, suspenders=None,
                 extra_procedures=None, extra_config="", preflight=False):
        """extra_procedures: {relative path: YAML text} added to a temporary copy of the
        repository's procedures/, which the daemon's `procedures:` then points at.
        preflight: whether `start` makes the preflight's checks (preflight_before_start, true
        in production); off by default here, because a test cannot synchronise the machine's
        clock nor wait 4 h for a soak (preflight_test.py turns it on, with a time-source double
        and a seeded history)."""
        self.build = os.path.abspath(build)
        self.source = os.path.abspath(source)
        build, source = self.build, self.source
        self.dir = tempfile.mkdtemp(prefix="gyrocald-test-")
        self.stations = os.path.join(self.dir, "stations")
        os.makedirs(self.stations)
        shutil.copytree(os.path.join(source, "config", "protocols"),
                        os.path.join(self.stations, "protocols"))
        with open(os.path.join(source, "config", "sim.yaml")) as f:
            text = f.read()
        # The sim: section is last in sim.yaml; extra keys go at its top.
        text = text.replace("\nsim:\n", "\nsim:\n" + station_extra, 1)
        with open(os.path.join(self.stations, "sim.yaml"), "w") as f:
            f.write(text)
        self.procedures = os.path.join(source, "procedures")
        if extra_procedures:
            self.procedures = os.path.join(self.dir, "procedures")
            shutil.copytree(os.path.join(source, "procedures"), self.procedures)
            for rel, body in extra_procedures.items():
                path = os.path.join(self.procedures, rel)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "w") as f:
                    f.write(body)
        self.socket = os.path.join(self.dir, "run", "gyrocald.sock")
        self.database = os.path.join(self.dir, "journal.sqlite")
        self.config = os.path.join(self.dir, "gyrocald.yaml")
        lines = [
            f"socket: {self.socket}",
            f"database: {self.database}",
            f"plugins: {os.path.join(build, 'plugins')}",
            f"stations: {self.stations}",
            f"procedures: {self.procedures}",
            "log: { level: info, sink: stderr }",
            f"sim_speed: {speed}",
            f"preflight_before_start: {'true' if preflight else 'false'}",
        ]
        if suspenders:
            lines.append("suspenders: " + json.dumps(suspenders))
        if extra_config:
            lines.append(extra_config.rstrip("\n"))
        with open(self.config, "w") as f:
            f.write("\n".join(lines) + "\n")
        self.proc = None
        self.mounts = []  # tmpfs mounted by journal_on_tmpfs(), unmounted by close()
        self.log = open(os.path.join(self.dir, "gyrocald.log"), "ab")

    def gyrocald(self):
        return os.path.join(self.build, "daemon", "gyrocald", "gyrocald")

    def gyrocal(self):
        return os.path.join(self.build, "daemon", "cli", "gyrocal")

    def start(self, nofile=None, args=()):
        """nofile: the daemon's RLIMIT_NOFILE (soft and hard), as systemd's LimitNOFILE= sets;
        args: more arguments for gyrocald (e.g. --new-journal)."""
        preexec = None
        if nofile is not None:
            import resource

            def preexec():
                resource.setrlimit(resource.RLIMIT_NOFILE, (nofile, nofile))
        self.proc = subprocess.Popen([self.gyrocald(), "--config", self.config, *args],
                                     stdout=self.log, stderr=self.log, preexec_fn=preexec)
        deadline = time.time() + scaled(20)
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"gyrocald exited with {self.proc.returncode}; "
                                     f"log: {self.log_text()}")
            if os.path.exists(self.socket):
                r = self.cli("list", check=False)
                if r.returncode == 0:
                    return
            time.sleep(0.05)
        raise AssertionError("gyrocald did not come up; log: " + self.log_text())

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=scaled(10))

    def term(self):
        self.proc.send_signal(signal.SIGTERM)
        return self.proc.wait(timeout=scaled(60))

    def cli(self, *args, check=True, timeout=120):
        args = list(args)
        # Control verbs name the session's operator; the tests' sessions are alice's unless a
        # test says otherwise.
        if args and args[0] in ("pause", "resume", "abort", "confirm") and "--operator" not in args:
            args += ["--operator", "alice"]
        # Even where the exit code does not matter (check=False), a report does.
        r = run([self.gyrocal(), "--socket", self.socket] + args, timeout)
        if check and r.returncode != 0:
            raise AssertionError(f"gyrocal {' '.join(args)} exited {r.returncode}: "
                                 f"{r.stdout}{r.stderr}")
        return r

    def json(self, *args):
        return json.loads(self.cli(*args, "--json").stdout)

    def status(self, session):
        return self.json("status", session)["session"]

    def start_session(self, procedure, operator="alice", unattended=False):
        """The id `gyrocal start` prints alone on the first line of its stdout."""
        args = ["start", "--station", "sim", "--procedure", procedure,
                "--instrument-model", "FOG-1", "--instrument-serial", "SN42",
                "--operator", operator]
        if unattended:
            args.append("--unattended")
        # A session just aborted keeps its station until its thread has stopped the table.
        deadline = time.time() + 10
        while True:
            r = self.cli(*args, check=False)
            if r.returncode == 0 or "(busy)" not in r.stderr or time.time() > deadline:
                break
            time.sleep(0.1)
        if r.returncode != 0:
            raise AssertionError(f"gyrocal {' '.join(args)} exited {r.returncode}: "
                                 f"{r.stdout}{r.stderr}")
        return r.stdout.splitlines()[0].strip()

    def wait_for(self, session, predicate, what, seconds=120):
        deadline = time.time() + scaled(seconds)
        s = None
        while time.time() < deadline:
            s = self.status(session)
            if predicate(s):
                return s
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for {what}; last status {s}; "
                             f"log: {self.log_text()}")

    def events(self, session, kind=None):
        events = self.json("show", session)["events"]
        return [e for e in events if kind is None or e["kind"] == kind]

    def wait_exit(self, seconds=60):
        """The daemon's exit code, once it has exited on its own."""
        return self.proc.wait(timeout=scaled(seconds))

    def raw(self):
        """A raw control connection (banner already read)."""
        return RawClient(self.socket)

    def readings(self, session):
        db = sqlite3.connect(self.database)
        try:
            return db.execute("SELECT reading_index, run_key FROM readings WHERE session_id = ? "
                              "ORDER BY reading_index", (session,)).fetchall()
        finally:
            db.close()

    def log_text(self, tail=4000):
        self.log.flush()
        with open(os.path.join(self.dir, "gyrocald.log"), errors="replace") as f:
            text = f.read()
        return text if tail is None else text[-tail:]

    def log_bytes(self):
        self.log.flush()
        with open(os.path.join(self.dir, "gyrocald.log"), "rb") as f:
            return f.read()

    def rss_kib(self):
        return status_kib(self.proc.pid, "VmRSS")

    def check_alive(self, during):
        """Raises, with the exit status and the log's tail, if gyrocald has gone."""
        code = self.proc.poll()
        if code is not None:
            how = f"signal {-code}" if code < 0 else f"exit {code}"
            raise AssertionError(f"gyrocald ended ({how}) during {during}; log:\n"
                                 f"{self.log_text()}")

    def http_port(self, seconds=10):
        """The port the web console bound (`http: {listen: 127.0.0.1:0}`), from its log line."""
        deadline = time.time() + scaled(seconds)
        while time.time() < deadline:
            m = re.search(r"http: listening on https?://127\.0\.0\.1:(\d+)", self.log_text(20000))
            if m:
                return int(m.group(1))
            time.sleep(0.05)
        raise AssertionError("the daemon did not say which port it bound; log: " +
                             self.log_text())

    def create_token(self, name, scope, operator=None):
        """`gyrocal token create`: the token, which it prints alone on stdout."""
        args = ["token", "create", "--name", name, "--scope", scope]
        if operator:
            args += ["--operator", operator]
        return self.cli(*args).stdout.splitlines()[0].strip()

    def keep(self):
        """Instead of close(): stops the daemon and leaves its folder for a look."""
        if self.proc and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=10)
        self.log.close()
        print(f"kept {self.dir} (config, journal, gyrocald.log)")

    def reference_run(self, procedure, session, date, out):
        """The same procedure by `gyrocal run`, in-process, for the same seed and identity."""
        r = run([self.gyrocal(), "run", "--station", os.path.join(self.stations, "sim.yaml"),
                 "--procedure", os.path.join(self.source, "procedures", procedure), "--out", out,
                 "--session-id", session, "--date", date, "--instrument-model", "FOG-1",
                 "--instrument-serial", "SN42", "--operator", "alice",
                 "--plugins", os.path.join(self.build, "plugins"), "--yes",
                 # The daemon's certificates carry its station key's fingerprint (issue 30).
                 "--record-key",
                 os.path.join(os.path.dirname(self.database), "station-key.pem.pub")], 300)
        if r.returncode != 0:
            raise AssertionError("gyrocal run failed: " + r.stderr)

    def journal_on_tmpfs(self, size="8m"):
        """Moves the journal (and so the history and the documents beside it) onto a small
        tmpfs of its own, for the disk-full tests; the mount point, or None when a tmpfs cannot
        be mounted here (the caller skips, saying so). Call before start(); close() unmounts."""
        mount = os.path.join(self.dir, "journal-fs")
        os.makedirs(mount, exist_ok=True)
        if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", mount],
                          capture_output=True).returncode != 0:
            return None
        self.mounts.append(mount)
        self.database = os.path.join(mount, "journal.sqlite")
        with open(self.config) as f:
            text = f.read()
        with open(self.config, "w") as f:
            f.write("\n".join(f"database: {self.database}" if line.startswith("database:")
                              else line for line in text.splitlines()) + "\n")
        return mount

    def close(self):
        """Stops the daemon, then fails on a sanitizer report in its log. Called from a
        `finally:`, so an exception on its way out means the test failed: the log is printed."""
        failed = sys.exc_info()[0] is not None
        hung = False
        if self.proc and self.proc.poll() is None:
            # SIGTERM, not SIGKILL: LeakSanitizer runs only when the daemon exits by itself.
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=scaled(60))
            except subprocess.TimeoutExpired:
                hung = True
                self.proc.kill()
                self.proc.wait(timeout=scaled(10))
        self.log.close()
        try:
            with open(os.path.join(self.dir, "gyrocald.log"), errors="replace") as f:
                text = f.read()
            marker = sanitizer_report(text)
            if failed or hung or marker:
                sys.stderr.write(f"--- gyrocald log ---\n{text}\n--- end of gyrocald log ---\n")
            if failed:
                return  # the test's own exception goes on
            if marker:
                raise AssertionError(f"gyrocald: sanitizer report ({marker}); its log is above")
            if hung:
                raise AssertionError(f"gyrocald did not exit within {scaled(60):.0f} s of "
                                     "SIGTERM; its log is above")
        finally:
            for mount in self.mounts:
                subprocess.run(["umount", "-l", mount], capture_output=True)
            shutil.rmtree(self.dir, ignore_errors=True)


class RawClient:
    """One control connection by the socket module: line-delimited JSON, every read bounded."""

    def __init__(self, path, timeout=10.0):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(scaled(timeout))
        self.sock.connect(path)
        self.pending = b""
        self.banner = json.loads(self.line())

    def send_bytes(self, data):
        self.sock.sendall(data)

    def send(self, obj):
        self.sock.sendall((json.dumps(obj) + "\n").encode())

    def line(self, timeout=10.0):
        """The next line, or AssertionError when none comes within `timeout`; b"" at EOF."""
        deadline = time.time() + scaled(timeout)
        while b"\n" not in self.pending:
            left = deadline - time.time()
            if left <= 0:
                raise AssertionError(f"no reply line within {scaled(timeout)} s")
            self.sock.settimeout(left)
            try:
                chunk = self.sock.recv(65536)
            except socket.timeout:
                continue
            if not chunk:
                raise EOFError("the daemon closed the connection")
            self.pending += chunk
        line, _, self.pending = self.pending.partition(b"\n")
        return line.decode()

    def reply(self, timeout=10.0):
        """The next reply (event lines skipped)."""
        while True:
            msg = json.loads(self.line(timeout))
            if msg.get("class") != "EVENT":
                return msg

    def request(self, obj, timeout=10.0):
        self.send(obj)
        return self.reply(timeout)

    def close(self):
        self.sock.close()


# records_test.py's and hostile_test.py's: two K runs, then a prompt between the last run and
# the results: the moment to fill the disk.
PROMPT_LAST = """\
procedure: prompt-last
spec_clause: "7.1"
title: Two K runs, then a prompt before the results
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
  - prompt: "the runs are done; confirm to make the results"
analysis:
  items: [K]
"""
