"""What the two vendor controller peers share (peer_pi_gcs2.py, peer_smc100.py; the contract
is tests/peers/VENDORS.md): the fault options of a real link, a TCP listener for PI's Ethernet
port, and a link wrapper so one controller serves a TCP connection and a pty alike. Stdlib
only.

Faults, each an option of peer_station.py (counted over every link of one controller):
  --vendor-drop-reply N       the N-th reply is not sent (the request was executed);
  --vendor-latency-ms N       each request is executed and answered N ms after it arrived,
                              one at a time (a controller busy with its servo loop);
  --vendor-garbage N          N bytes of line noise (no terminator among them) go out just
                              before reply number --vendor-garbage-reply (1st by default);
  --vendor-following-error-at-move N   (in each controller) the N-th move stops half way;
  --vendor-hangup-on CMD[:N]  the N-th request CMD (1st by default) is executed, then the
                              link drops before its reply; back after --vendor-hangup-down-s.
"""

import socket
import threading
import time

from peer_common import log

# Line noise: bytes a UART shows after a glitch, none of them CR, LF or a space (so it cannot
# end a reply line nor pass as the PI continuation mark).
GARBAGE = bytes([0xFF, 0x00, 0xFE, 0x7F, 0x80, 0x3F, 0x23, 0x21])


def parse_hangup_on(text):
    if not text:
        return None
    word, _, n = text.partition(":")
    return word.upper(), int(n) if n else 1


class VendorFaults:
    """The reply-side faults of one controller, shared by all its links."""

    def __init__(self, name, args):
        self.name = name
        self.lock = threading.Lock()
        self.replies = 0  # replies the controller produced (sent, dropped or lost)
        self.dropped = 0
        self.drop_at = args.vendor_drop_reply
        self.latency_s = args.vendor_latency_ms / 1000.0
        self.garbage = args.vendor_garbage
        self.garbage_at = args.vendor_garbage_reply
        self.hangup = parse_hangup_on(args.vendor_hangup_on)
        self.hangup_down_s = args.vendor_hangup_down_s
        self.hangup_done = False
        self.seen = {}  # request word -> how many received

    def before_request(self):
        if self.latency_s > 0:
            time.sleep(self.latency_s)

    def hangs_up_after(self, word):
        """Counts request `word`; True when the link is to drop after executing it."""
        with self.lock:
            self.seen[word] = self.seen.get(word, 0) + 1
            if self.hangup and not self.hangup_done and (word, self.seen[word]) == self.hangup:
                self.hangup_done = True
                return True
            return False

    def send(self, link, data):
        """Send one reply (bytes) on `link`, or not, as the faults say."""
        with self.lock:
            self.replies += 1
            n = self.replies
        if n == self.drop_at:
            self.dropped += 1
            log("%s: reply #%d dropped: %r" % (self.name, n, data))
            return
        if self.garbage and n == self.garbage_at:
            noise = (GARBAGE * (self.garbage // len(GARBAGE) + 1))[:self.garbage]
            log("%s: %d garbage bytes before reply #%d" % (self.name, len(noise), n))
            data = noise + data
        link.write(data)


class PtyEnd:
    """A PtyLink as a controller's link."""

    def __init__(self, pty):
        self.pty = pty
        self.kind = "pty"

    def write(self, data):
        self.pty.write(data)

    def hang_up(self, down_s):
        self.pty.hangup_after_handler(down_s)


class TcpEnd:
    """One accepted TCP connection as a controller's link."""

    def __init__(self, conn, server):
        self.conn = conn
        self.server = server
        self.kind = "tcp"
        self.closed = False

    def write(self, data):
        if self.closed:
            return
        try:
            self.conn.sendall(data)
        except OSError:
            self.closed = True

    def hang_up(self, down_s):
        self.server.hang_up(self, down_s)


class TcpServer:
    """A listener on 127.0.0.1:port (0: ephemeral). Each connection gets its own reader
    thread and parser (on_bytes(end, data), data None when it closes); a hang-up closes the
    connection and, for down_s, closes every new one at once (the controller rebooting)."""

    def __init__(self, name, port, make_parser):
        self.name = name
        self.make_parser = make_parser
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind(("127.0.0.1", port))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.down_until = 0.0
        self.hangups = 0
        threading.Thread(target=self.accept_loop, daemon=True).start()

    def accept_loop(self):
        while True:
            conn, _ = self.sock.accept()
            if time.monotonic() < self.down_until:
                log("%s: connection refused while down" % self.name)
                conn.close()
                continue
            conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            end = TcpEnd(conn, self)
            threading.Thread(target=self.serve, args=(end,), daemon=True).start()

    def serve(self, end):
        on_bytes = self.make_parser(end)
        while not end.closed:
            try:
                data = end.conn.recv(4096)
            except OSError:
                break
            if not data:
                break
            on_bytes(data)
        end.closed = True
        try:
            end.conn.close()
        except OSError:
            pass

    def hang_up(self, end, down_s):
        self.hangups += 1
        log("%s: hang-up (connection closed, connects refused for %.1f s)" % (self.name, down_s))
        self.down_until = time.monotonic() + down_s
        end.closed = True
        try:
            end.conn.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
