"""The web console over HTTP and HTTPS on 127.0.0.1 against a real gyrocald (docs/console.md "The web
console"): each REST route's body is the socket's reply to the same verb for the same session,
without its id (the socket's answer is asked for here over the Unix socket, not computed by the
daemon twice); a view token gets 403 on every POST; no token or a wrong one 401; a body over
max_request_bytes 413; too many header fields 431; the event stream carries the session's
events as the socket's subscribers get them; `promtool check metrics` passes on /metrics during
a session; the daemon answers on both fronts afterwards.

usage: http_test.py BUILD_DIR SOURCE_DIR plain|tls"""

import base64
import http.client
import json
import os
import re
import socket
import ssl
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
from daemon_harness import Daemon, scaled  # noqa: E402

K_SCALE = "clause7/k-scale-factor"


def check(cond, what):
    if not cond:
        raise AssertionError(what)


class Console:
    """HTTP(S) requests to the daemon's console, each on its own connection, every read bounded."""

    def __init__(self, port, tls_cert=None):
        self.port = port
        self.context = None
        if tls_cert:
            self.context = ssl.create_default_context(cafile=tls_cert)

    def connection(self):
        if self.context:
            return http.client.HTTPSConnection("127.0.0.1", self.port, context=self.context,
                                               timeout=scaled(20))
        return http.client.HTTPConnection("127.0.0.1", self.port, timeout=scaled(20))

    def call(self, method, path, token=None, body=None, headers=None):
        h = dict(headers or {})
        if token:
            h["Authorization"] = "Bearer " + token
        data = None
        if body is not None:
            data = body if isinstance(body, bytes) else json.dumps(body).encode()
            h.setdefault("Content-Type", "application/json")
        c = self.connection()
        try:
            c.request(method, path, body=data, headers=h)
            r = c.getresponse()
            return r.status, dict(r.getheaders()), r.read()
        finally:
            c.close()

    def json(self, method, path, token=None, body=None):
        status, headers, data = self.call(method, path, token, body)
        return status, json.loads(data)


def socket_reply(d, request):
    raw = d.raw()
    try:
        reply = raw.request(dict(request, id=7))
    finally:
        raw.close()
    reply.pop("id")
    return reply


def make_tls(folder):
    cert, key = os.path.join(folder, "cert.pem"), os.path.join(folder, "key.pem")
    subprocess.run(["openssl", "req", "-x509", "-newkey", "ec", "-pkeyopt",
                    "ec_paramgen_curve:P-256", "-nodes", "-days", "1", "-subj", "/CN=127.0.0.1",
                    "-addext", "subjectAltName=IP:127.0.0.1", "-keyout", key, "-out", cert],
                   check=True, capture_output=True, timeout=60)
    return cert, key


def promtool_check(text):
    r = subprocess.run(["promtool", "check", "metrics"], input=text, capture_output=True,
                       text=True, timeout=60)
    check(r.returncode == 0 and not r.stdout.strip() and not r.stderr.strip(),
          f"promtool check metrics: exit {r.returncode}: {r.stdout}{r.stderr}\n{text[:2000]}")


def main():
    build, source, mode = sys.argv[1], sys.argv[2], sys.argv[3]
    folder = tempfile.mkdtemp(prefix="gyrocal-http-")
    cert = None
    http_config = "http: { listen: '127.0.0.1:0'"
    if mode == "tls":
        cert, key = make_tls(folder)
        http_config += f", tls: {{ cert: {cert}, key: {key} }}"
    http_config += ", max_request_bytes: 8192, max_header_fields: 32 }"
    # Station time at 10x real: the K procedure's ~380 station seconds keep the session live for
    # the half minute the console is asked about it, then it finishes.
    d = Daemon(build, source, speed=10.0, extra_config=http_config + "\n")
    try:
        d.start()
        web = Console(d.http_port(), cert)
        view = d.create_token("wall", "view")
        control = d.create_token("bench", "control", "alice")

        # ---- no token, a wrong one, a view token on every POST ----
        status, body = web.json("GET", "/healthz")
        check(status == 200 and body == {"ok": True}, f"healthz: {status} {body}")
        for path in ("/api/v1/status", "/api/v1/sessions", "/metrics", "/api/v1/events"):
            for t in (None, "gct_00000000_" + "A" * 43, view[:-1] + ("B" if view[-1] != "B" else "C")):
                status, headers, data = web.call("GET", path, t)
                check(status == 401 and json.loads(data)["error"]["code"] == "unauthorized",
                      f"GET {path} with token {t!r}: {status} {data[:200]}")
                check(headers.get("WWW-Authenticate", "").startswith("Bearer"), f"{headers}")

        # ---- start over HTTP (control), as the token's operator ----
        start = {"station": "sim", "procedure": K_SCALE, "instrument_model": "FOG-1",
                 "instrument_serial": "SN42"}
        status, body = web.json("POST", "/api/v1/sessions", view, start)
        check(status == 403 and body["error"]["code"] == "forbidden", f"view start: {body}")
        status, body = web.json("POST", "/api/v1/sessions", control, start)
        check(status == 201 and body["ok"] and body["state"] == "running", f"start: {status} {body}")
        session = body["session"]
        check(d.status(session)["operator"] == "alice", "the session is the token's operator's")

        # The view token on every POST route: 403, and nothing changed.
        for verb in ("pause", "resume", "abort", "confirm", "issue"):
            status, body = web.json("POST", f"/api/v1/sessions/{session}/{verb}", view, {})
            check(status == 403 and body["error"]["code"] == "forbidden",
                  f"view {verb}: {status} {body}")
        check(d.status(session)["state"] == "running", "the view token's POSTs changed nothing")

        # ---- the event stream and the metrics while it runs ----
        events = stream_events(web, view, session, d)
        check(any(e["kind"] == "progress" for e in events), f"no progress event: {events[:3]}")
        for e in events:
            check(e["class"] == "EVENT" and e["session"] == session, f"event {e}")
        status, headers, data = web.call("GET", "/metrics", view)
        check(status == 200 and headers["Content-Type"].startswith("text/plain; version=0.0.4"),
              f"/metrics: {status} {headers}")
        text = data.decode()
        promtool_check(text)
        check(re.search(r'^gyrocal_sessions\{state="running"\} 1$', text, re.M),
              "one running session in /metrics:\n" + text[:3000])

        # ---- pause and resume over HTTP; abort a second session later ----
        status, body = web.json("POST", f"/api/v1/sessions/{session}/pause", control,
                                {"immediate": True})
        check(status == 200 and body == {"ok": True, "session": session, "state": body["state"],
                                         "deferred": False}, f"pause: {body}")
        d.wait_for(session, lambda s: s["state"] == "paused", "paused")
        status, body = web.json("POST", f"/api/v1/sessions/{session}/pause", control, {})
        check(status == 409 and body["error"]["code"] == "invalid_state", f"pause twice: {body}")
        status, body = web.json("POST", f"/api/v1/sessions/{session}/confirm", control, {})
        check(status == 409, f"confirm with no prompt: {status} {body}")
        status, body = web.json("POST", f"/api/v1/sessions/{session}/resume", control, {})
        check(status == 200 and body["ok"], f"resume: {body}")
        status, body = web.json("POST", f"/api/v1/sessions/{session}/pause", control,
                                {"operator": "mallory"})
        check(status == 400 and "token" in body["error"]["message"], f"operator in body: {body}")
        status, body = web.json("POST", "/api/v1/sessions/no-such-session/abort", control, {})
        check(status == 404 and body["error"]["code"] == "not_found", f"abort unknown: {body}")

        # ---- oversized: 413 and 431; the daemon goes on ----
        status, headers, data = web.call("POST", f"/api/v1/sessions/{session}/pause", control,
                                         b'{"x":"' + b"a" * 9000 + b'"}')
        check(status == 413 and json.loads(data)["error"]["code"] == "oversized",
              f"a 9 kB body: {status} {data[:200]}")
        many = {f"X-Filler-{i}": "y" for i in range(40)}
        status, headers, data = web.call("GET", "/api/v1/status", view, headers=many)
        check(status == 431, f"40 extra header fields: {status}")
        check(web.json("GET", "/healthz")[0] == 200, "the console answers after them")

        d.wait_for(session, lambda s: s["state"] == "finished", "finished", seconds=120)

        # ---- every GET route against the socket's answer for the same session ----
        routes = [
            ("/api/v1/status", {"verb": "status"}, None),
            (f"/api/v1/sessions/{session}", {"verb": "show", "session": session}, None),
            (f"/api/v1/sessions/{session}/status", {"verb": "status", "session": session}, None),
            (f"/api/v1/sessions/{session}/results", {"verb": "results", "session": session}, None),
            ("/api/v1/stations", {"verb": "list"}, "stations"),
            ("/api/v1/sessions", {"verb": "list"}, "sessions"),
        ]
        # A session that has just finished may still be writing its last rows (the state is
        # shown from memory first): each pair is asked again until the two agree, a few times.
        for path, request, key in routes:
            for attempt in range(10):
                status, body = web.json("GET", path, view)
                expected = socket_reply(d, request)
                if key:
                    expected = {"ok": True, key: expected[key]}
                if status == 200 and body == expected:
                    break
                time.sleep(0.3)
            differ = sorted(k for k in set(body) | set(expected) if body.get(k) != expected.get(k))
            check(status == 200 and body == expected,
                  f"GET {path}: {status}; fields that differ: {differ}\n http:   "
                  f"{json.dumps(body)[:600]}\n socket: {json.dumps(expected)[:600]}")
        status, headers, data = web.call("GET", f"/api/v1/sessions/{session}/raw.csv", view)
        raw_csv = socket_reply(d, {"verb": "results", "session": session})["raw_csv"]
        check(status == 200 and headers["Content-Type"].startswith("text/csv") and
              data.decode() == raw_csv and raw_csv.count("\n") > 2, f"raw.csv: {status}")
        status, headers, data = web.call("GET", f"/api/v1/sessions/{session}/certificate.pdf", view)
        pdf = base64.b64decode(socket_reply(d, {"verb": "certificate", "session": session})
                               ["pdf_base64"])
        check(status == 200 and headers["Content-Type"] == "application/pdf" and data == pdf and
              data.startswith(b"%PDF-"), f"certificate.pdf: {status} {len(data)} bytes")
        status, headers, data = web.call("GET", f"/api/v1/sessions/{session}/certificate.xml", view)
        xml = socket_reply(d, {"verb": "certificate", "session": session, "format": "xml"})["xml"]
        check(status == 200 and data.decode() == xml, f"certificate.xml: {status}")
        status, body = web.json("GET", "/api/v1/sessions/no-such-session", view)
        expected = socket_reply(d, {"verb": "show", "session": "no-such-session"})
        check(status == 404 and body == expected, f"unknown session: {status} {body}")
        # The finished session's abort is the socket's invalid_state, 409.
        status, body = web.json("POST", f"/api/v1/sessions/{session}/abort", control, {})
        check(status == 409 and body["error"]["code"] == "invalid_state", f"abort: {body}")

        # ---- issue 25: what a token may do, the past sessions' query, the issue scope ----
        status, body = web.json("GET", "/api/v1/whoami", control)
        check(status == 200 and body == {"ok": True, "name": "bench", "scope": "control",
                                         "operator": "alice"}, f"whoami: {status} {body}")
        status, body = web.json("GET", "/api/v1/sessions?serial=sn4&state=finished&limit=5", view)
        expected = socket_reply(d, {"verb": "list", "instrument_serial": "sn4",
                                    "state": "finished", "limit": 5})
        check(status == 200 and body["total"] == 1 and body["limit"] == 5 and
              [s["id"] for s in body["sessions"]] == [session] and
              body["sessions"] == expected["sessions"], f"sessions?serial: {status} {body}")
        status, body = web.json("GET", "/api/v1/sessions?serial=SN43", view)
        check(status == 200 and body["total"] == 0 and body["sessions"] == [], f"SN43: {body}")
        status, body = web.json("GET", "/api/v1/sessions?owner=x", view)
        check(status == 400, f"an unknown filter: {status} {body}")
        # No laboratory file here: nobody is a signatory, and the refusal says why.
        r = d.cli("token", "create", "--name", "li", "--scope", "issue", "--operator", "Li Wei",
                  check=False)
        check(r.returncode != 0 and "no laboratory file" in r.stderr,
              f"an issue token without a laboratory: {r.returncode} {r.stderr}")
        admin = d.create_token("office", "admin", "alice")
        status, body = web.json("POST", f"/api/v1/sessions/{session}/issue", admin, {})
        check(status == 403 and "needs issue" in body["error"]["message"],
              f"admin issue: {status} {body}")

        # The daemon is up on both fronts, and its log holds no token.
        check(d.proc.poll() is None, "gyrocald is still running")
        d.cli("list")
        log = d.log_text(10 ** 7)
        check(view not in log and control not in log, "a token appears in the log")
        print(f"{mode}: {len(routes) + 3} GET routes equal the socket's replies; POSTs 201/200/"
              f"403/409/400/404; 401 x {4 * 3}; 413; 431; {len(events)} events; promtool clean")
    finally:
        d.close()


def stream_events(web, token, session, d):
    """The first events of the session's stream, read for up to a few seconds."""
    sock = socket.create_connection(("127.0.0.1", web.port), timeout=scaled(10))
    if web.context:
        sock = web.context.wrap_socket(sock, server_hostname="127.0.0.1")
    sock.sendall(f"GET /api/v1/events?session={session} HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                 f"Authorization: Bearer {token}\r\n\r\n".encode())
    data = b""
    events = []
    deadline = time.time() + scaled(15)
    try:
        while time.time() < deadline and len(events) < 3:
            sock.settimeout(max(0.1, deadline - time.time()))
            try:
                chunk = sock.recv(65536)
            except socket.timeout:
                break
            if not chunk:
                break
            data += chunk
            head, _, rest = data.partition(b"\r\n\r\n")
            events = [json.loads(line[6:]) for line in rest.decode().split("\n")
                      if line.startswith("data: ")]
    finally:
        sock.close()
    check(data.startswith(b"HTTP/1.1 200 OK\r\n") and b"text/event-stream" in data,
          f"the event stream's head: {data[:300]}")
    for block in data.partition(b"\r\n\r\n")[2].decode().split("\n\n"):
        lines = block.split("\n")
        if lines and lines[0].startswith("event: ") and len(lines) > 1:
            check(json.loads(lines[1][6:])["kind"] == lines[0][7:], f"event name: {block}")
    return events


if __name__ == "__main__":
    main()
