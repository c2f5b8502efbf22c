"""Shared by the peer's modules (peer_station.py): its clock, its log and the pseudo-terminal
link with a stable symlink and hang-ups. Stdlib only."""

import os
import select
import sys
import threading
import time
import tty

T0 = time.monotonic()


def now():
    return time.monotonic() - T0


def log(msg):
    sys.stderr.write("peer %8.3f: %s\n" % (now(), msg))
    sys.stderr.flush()


def parse_hangup(text):
    if not text:
        return None
    t, d = text.split(":")
    return float(t), float(d)


# --------------------------------------------------------------------------------------------
# Pseudo-terminals with a stable symlink and scheduled hang-ups


class PtyLink:
    """A pty whose slave is exposed at a symlink: the link's stable path, which a driver opens
    again after a hang-up (the pty's own /dev/pts/N changes). hangup=(T, D): T seconds after the
    first byte received, close the pty; D seconds later open a new one and re-point the symlink
    to it atomically. hangup_after_handler(D) does the same at once, from the reader thread (the
    handler of a request asks for it: --line-hangup-on)."""

    def __init__(self, name, link_path, hangup=None):
        self.name = name
        self.link = link_path
        self.hangup = hangup
        self.master = None
        self.slave = None
        self.first_rx = None
        self.hung_up = False
        self.pending_hangup = None  # seconds away, set by a handler on the reader thread
        self.hangups = 0
        self.wlock = threading.Lock()
        self.open_new()

    def hangup_after_handler(self, down_s):
        """Called by on_bytes (the reader thread): once it returns, the pty is closed (the
        driver's slave sees end of file and HUP) and comes back after down_s at the same
        symlink; bytes received after the request that asked for it are lost with the line."""
        self.pending_hangup = down_s

    def _hang_up(self, down_s, on_bytes):
        self.hangups += 1
        log("%s: hang-up (closing the pty for %.1f s)" % (self.name, down_s))
        self.close()
        time.sleep(down_s)
        self.open_new()
        log("%s: back" % self.name)
        on_bytes(None)  # reset the parser

    def open_new(self):
        master, slave = os.openpty()
        tty.setraw(slave)
        tty.setraw(master)
        os.set_blocking(master, False)
        path = os.ttyname(slave)
        tmp = self.link + ".tmp"
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        os.symlink(path, tmp)
        os.rename(tmp, self.link)
        self.master, self.slave = master, slave
        log("%s: %s -> %s" % (self.name, self.link, path))

    def close(self):
        with self.wlock:
            for fd in (self.master, self.slave):
                if fd is not None:
                    try:
                        os.close(fd)
                    except OSError:
                        pass
            self.master = self.slave = None

    def write_nowait(self, data):
        """Write what the pty takes now and drop the rest, as a UART overruns a host that
        does not read (a frame may be cut short: the host resynchronises). Returns the
        number of bytes dropped."""
        with self.wlock:
            if self.master is None:
                return len(data)
            try:
                n = os.write(self.master, data)
            except BlockingIOError:
                n = 0
            except OSError:
                return len(data)
            return len(data) - n

    def write(self, data):
        with self.wlock:
            if self.master is None:
                return
            end = time.monotonic() + 1.0
            while data and time.monotonic() < end:
                try:
                    n = os.write(self.master, data)
                    data = data[n:]
                except BlockingIOError:
                    time.sleep(0.001)
                except OSError:
                    return

    def run(self, on_bytes):
        """Read forever, calling on_bytes(data); handles the scheduled hang-up."""
        while True:
            if self.hangup and self.first_rx is not None and not self.hung_up:
                T, D = self.hangup
                if now() - self.first_rx >= T:
                    self.hung_up = True
                    self._hang_up(D, on_bytes)
                    continue
            fd = self.master
            try:
                r, _, _ = select.select([fd], [], [], 0.05)
            except (OSError, ValueError):
                time.sleep(0.05)
                continue
            if not r:
                continue
            try:
                data = os.read(fd, 4096)
            except BlockingIOError:
                continue
            except OSError:
                # EIO: no one has the slave open (we keep ours, so rarely); keep waiting
                time.sleep(0.01)
                continue
            if data:
                if self.first_rx is None:
                    self.first_rx = now()
                on_bytes(data)
                if self.pending_hangup is not None:
                    down_s, self.pending_hangup = self.pending_hangup, None
                    self._hang_up(down_s, on_bytes)
