"""gyrocald speaks sd_notify(3) as Type=notify and WatchdogSec= expect: READY=1 once its
stations' drivers answered and its socket is up, WATCHDOG=1 at least every half of
$WATCHDOG_USEC, STOPPING=1 on SIGTERM, then exit 0. A datagram socket stands in for systemd.

usage: notify_test.py BUILD_DIR SOURCE_DIR"""

import os
import signal
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon  # noqa: E402


def main():
    d = Daemon(sys.argv[1], sys.argv[2])
    notify_path = os.path.join(d.dir, "notify.sock")
    sink = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    sink.bind(notify_path)
    sink.settimeout(15)
    env = dict(os.environ, NOTIFY_SOCKET=notify_path, WATCHDOG_USEC="400000")
    proc = subprocess.Popen([d.gyrocald(), "--config", d.config], env=env,
                            stdout=d.log, stderr=d.log)
    try:
        first = sink.recv(4096).decode()
        if first != "READY=1":
            raise AssertionError(f"first notification {first!r}, not READY=1")
        # READY means the socket answers.
        if d.cli("list", check=False).returncode != 0:
            raise AssertionError("READY=1 came before the socket answered")
        # 400 ms watchdog: a ping at least every 200 ms; count them over 2 s.
        pings = 0
        deadline = time.time() + 2.0
        sink.settimeout(0.5)
        while time.time() < deadline:
            if sink.recv(4096).decode() == "WATCHDOG=1":
                pings += 1
        if pings < 8:
            raise AssertionError(f"{pings} watchdog pings in 2 s; at least 10 expected "
                                 "(one per half interval), 8 allowed for scheduling")
        proc.send_signal(signal.SIGTERM)
        sink.settimeout(10)
        seen = []
        while True:
            msg = sink.recv(4096).decode()
            seen.append(msg)
            if msg == "STOPPING=1":
                break
        rc = proc.wait(timeout=30)
        if rc != 0:
            raise AssertionError(f"exit {rc} after SIGTERM")
        print(f"READY=1, {pings} watchdog pings in 2 s, STOPPING=1, exit 0")
    finally:
        if proc.poll() is None:
            proc.kill()
        sink.close()
        d.close()


if __name__ == "__main__":
    main()
