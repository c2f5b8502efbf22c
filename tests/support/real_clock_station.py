"""The short procedure on the real clock against a separate, decoupled gyrocal-sim (issues 10
and 16, "What it must show"), for the benchmark tests/bench/bench_real_clock and the
integration test tests/integration/station/real_clock_test.py.

Each run starts its own gyrocal-sim (tests/data/real-clock/sim.yaml: sim.coupled_trigger
false), fills a station template of tests/data/real-clock/stations/ with the endpoints it
prints, asks `gyrocal validate --json` for the dry run's estimate and times `gyrocal run` on
that station (no sim: section, so the real clock). Every wait is bounded; everything is on
127.0.0.1 or a pty."""

import json
import os
import select
import signal
import string
import subprocess
import tempfile
import time

# (turntable, gyro): the station template tests/data/real-clock/stations/<t>-<g>.yaml.in.
COMBINATIONS = [("modbus", "can"), ("modbus", "serial"), ("line", "can"), ("line", "serial")]

DESCRIPTIONS = {
    "modbus": "Modbus TCP turntable",
    "line": "serial (line) turntable",
    "can": "CAN gyro (unix carrier)",
    "serial": "serial gyro (pty)",
}


def describe(combination):
    return f"{DESCRIPTIONS[combination[0]]} + {DESCRIPTIONS[combination[1]]}"


class Paths:
    def __init__(self, build_dir, source_dir):
        self.build = build_dir = os.path.abspath(build_dir)
        self.source = source_dir = os.path.abspath(source_dir)
        self.gyrocal = os.path.join(build_dir, "daemon", "cli", "gyrocal")
        self.sim = os.path.join(build_dir, "sim", "app", "gyrocal-sim")
        self.plugins = os.path.join(build_dir, "plugins")
        self.data = os.path.join(source_dir, "tests", "data", "real-clock")
        self.sim_config = os.path.join(self.data, "sim.yaml")
        self.procedure = os.path.join(self.data, "short.yaml")
        self.protocols = os.path.join(source_dir, "config", "protocols")

    def template(self, combination):
        return os.path.join(self.data, "stations", f"{combination[0]}-{combination[1]}.yaml.in")


class Simulator:
    """gyrocal-sim in its own process, stopped by SIGTERM (SIGKILL after 5 s)."""

    def __init__(self, paths, start_timeout_s=10.0):
        self.err = tempfile.TemporaryFile()
        self.proc = subprocess.Popen([paths.sim, "--config", paths.sim_config],
                                     stdout=subprocess.PIPE, stderr=self.err)
        ready, _, _ = select.select([self.proc.stdout], [], [], start_timeout_s)
        line = self.proc.stdout.readline() if ready else b""
        if not line:
            self.stop()
            raise RuntimeError(f"gyrocal-sim printed no endpoints in {start_timeout_s} s: "
                               f"{self.stderr_text()}")
        self.endpoints = json.loads(line)

    def stderr_text(self):
        self.err.seek(0)
        return self.err.read().decode(errors="replace")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5)
        self.proc.stdout.close()
        return self.proc.returncode

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()
        self.err.close()


def write_station(paths, combination, endpoints, path):
    port = endpoints["modbus_tcp"].rsplit(":", 1)[1] if endpoints.get("modbus_tcp") else ""
    with open(paths.template(combination)) as f:
        text = string.Template(f.read()).substitute(
            modbus_port=port, line=endpoints.get("line") or "", can=endpoints.get("can") or "",
            serial_gyro=endpoints.get("serial_gyro") or "", protocols=paths.protocols)
    with open(path, "w") as f:
        f.write(text)


def estimate_s(paths, station, timeout_s=30):
    """The dry run's station time: `gyrocal validate --json`'s estimated_duration_s."""
    p = subprocess.run([paths.gyrocal, "validate", "--station", station, "--procedure",
                        paths.procedure, "--plugins", paths.plugins, "--json"],
                       capture_output=True, text=True, timeout=timeout_s)
    if p.returncode != 0:
        raise RuntimeError(f"gyrocal validate: exit {p.returncode}: {p.stdout}{p.stderr}")
    return float(json.loads(p.stdout)["estimated_duration_s"])


class Result:
    def __init__(self, returncode, wall_s, estimate_s, stderr, results):
        self.returncode = returncode
        self.wall_s = wall_s
        self.estimate_s = estimate_s
        self.stderr = stderr
        self.results = results  # results.json, or None


def run_short(paths, combination, work_dir, timeout_s=120):
    """One run of the short procedure on a fresh simulator: gyrocal run's exit status, its
    wall time (the whole process: start-up, connects, the run, the outputs), the estimate."""
    with Simulator(paths) as sim:
        station = os.path.join(work_dir, "station.yaml")
        write_station(paths, combination, sim.endpoints, station)
        estimate = estimate_s(paths, station)
        out = os.path.join(work_dir, "out")
        start = time.monotonic()
        p = subprocess.run([paths.gyrocal, "run", "--station", station, "--procedure",
                            paths.procedure, "--out", out, "--plugins", paths.plugins, "--json",
                            "--date", "2026-12-21", "--session-id", "real-clock"],
                           capture_output=True, text=True, timeout=timeout_s)
        wall = time.monotonic() - start
        results = None
        if p.returncode == 0:
            with open(os.path.join(out, "results.json")) as f:
                results = json.load(f)
        stderr = p.stderr
        if p.returncode != 0:
            stderr += "\n--- gyrocal-sim ---\n" + sim.stderr_text()
        return Result(p.returncode, wall, estimate, stderr, results)
