"""A stand-in for gyrocald's web console, written from the documentation alone (docs/console.md
"The web console: HTTP, tokens, metrics and alerts", docs/control-api.md "Control API",
docs/metrology.md "Raw data CSV"), to develop the dashboard
page and test it without the daemon.

It serves the page at GET /, checks Bearer tokens and scopes (401 without a known token, with
WWW-Authenticate: Bearer; 403 `forbidden` for a scope that does not allow the request) and
plays one scripted session:

    readings 0..7     E, one every `tick` seconds (Eᵢ = (i − 3) × 0.5″, below)
    readings 8..13    Bs
    then              a prompt (p1) that holds the session until a control token confirms it
    readings 14..23   E again, then the session finishes.

Progress is readings done / 24 (the prompt holds it). The laboratory temperature, in STATUS
`environment`, is 20.00 + 0.01 × tick number °C. A second session (finished) and two stations,
one with a name that is HTML, are in the lists: the page must show them as text.

Run alone to look at the page by hand:
    python3 fake_console.py build/daemon/http/dashboard.html [--port 8470]   (the page as built)
"""

import argparse
import json
import queue
import threading
import time
import urllib.parse
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

VIEW_TOKEN = "gct_0000000a_" + "v" * 43
CONTROL_TOKEN = "gct_0000000b_" + "c" * 43
TOKENS = {VIEW_TOKEN: ("viewer", "view", None), CONTROL_TOKEN: ("alice", "control", "alice")}

SESSION = "20260105-100000-sim"
OLD_SESSION = "20260104-090000-sim"
HOSTILE_STATION = '<img src=x onerror="window.pwned=1">bench'
PROMPT_TEXT = 'Mount the instrument <b>upright</b> & confirm — 确认'
E_BEFORE, BS_COUNT, E_AFTER = 8, 6, 10
TOTAL = E_BEFORE + BS_COUNT + E_AFTER


def e_arcsec(i):
    """The scripted Eᵢ of E reading number i (0-based among the E readings), arc seconds."""
    return (i - 3) * 0.5


class Script:
    """The scripted session's state, advanced by a thread every `tick` seconds."""

    def __init__(self, tick):
        self.tick = tick
        self.lock = threading.Lock()
        self.subscribers = []          # queue.Queue per open event stream
        self.streams_opened = 0
        self.done = 0                  # readings taken
        self.ticks = 0
        self.state = "running"
        self.prompt = None             # {"id", "text"} while pending
        self.prompt_asked = False
        self.readings = []             # dicts as in a `reading` event, plus the CSV cells
        self.seq = 0
        self.events = []               # the journal's events (show)
        self.stop = threading.Event()
        self.journal("start", "started by alice")

    def journal(self, kind, reason):
        self.seq += 1
        e = {"seq": self.seq, "kind": kind, "reason": reason,
             "station_time_s": self.done * 10.0, "wall_time": "2026-01-05T10:00:00Z"}
        self.events.append(e)
        self.publish(kind, dict(e))

    def publish(self, kind, fields):
        line = json.dumps(dict({"class": "EVENT", "session": SESSION, "kind": kind}, **fields))
        for q in list(self.subscribers):
            q.put((kind, line))

    def drop_streams(self):
        """Ends every open event stream, as a daemon restart would."""
        with self.lock:
            for q in self.subscribers:
                q.put(None)

    def reading(self, i):
        if i < E_BEFORE or i >= E_BEFORE + BS_COUNT:
            n = i if i < E_BEFORE else i - BS_COUNT
            table = 30.0 * (n % 12 + 1)
            r = {"item": "E", "t_s": 12.0, "table_deg": table,
                 "gyro_deg": table + e_arcsec(n) / 3600.0, "point_deg": table}
        else:
            r = {"item": "Bs", "t_s": 300.0 * (i - E_BEFORE), "table_deg": 0.0,
                 "gyro_deg": 0.0001 * (i - E_BEFORE), "point_deg": None}
        return r

    def percent(self):
        return 100.0 * self.done / TOTAL

    def status(self):
        with self.lock:
            return {
                "id": SESSION, "station": "sim", "procedure": "test/dashboard.yaml",
                "state": self.state, "reason": "", "operator": "alice",
                "instrument": {"model": "FOG-1", "serial": "SN42"}, "unattended": False,
                "step": "prompt" if self.prompt else f"sample {self.done + 1}",
                "run": {"index": min(self.done, TOTAL - 1), "key": f"fake/{self.done}",
                        "count": TOTAL},
                "progress_pct": self.percent(), "eta_s": (TOTAL - self.done) * 3725.0,
                "elapsed_s": self.done * 10.0,
                "readings": {"committed": self.done, "total": TOTAL},
                "last_readings": [], "suspenders": [],
                "prompt": dict(self.prompt) if self.prompt else None,
                "pause_requested": False, "devices": [],
                "environment": {"temperature_c": 20.0 + 0.01 * self.ticks,
                                "humidity_pct": 45.0, "t_s": self.ticks * 2.0},
            }

    def run(self):
        while not self.stop.wait(self.tick):
            with self.lock:
                self.ticks += 1
                # The session starts when a page first listens, however long the browser took
                # to start: a slow start would otherwise miss the readings before the prompt.
                if self.state != "running" or self.prompt or not self.streams_opened:
                    continue
                if self.done == E_BEFORE + BS_COUNT and not self.prompt_asked:
                    self.prompt_asked = True
                    self.prompt = {"id": "p1", "text": PROMPT_TEXT}
                    self.journal("prompt", PROMPT_TEXT)
                    self.publish("prompt", {"prompt_id": "p1", "text": PROMPT_TEXT})
                    continue
                r = self.reading(self.done)
                self.readings.append(r)
                self.publish("reading", {"index": self.done, "run_key": f"fake/{self.done}",
                                         "item": r["item"], "t_s": r["t_s"],
                                         "gyro_deg": r["gyro_deg"], "table_deg": r["table_deg"]})
                self.done += 1
                self.publish("progress", {"percent": self.percent(),
                                          "eta_s": (TOTAL - self.done) * 3725.0,
                                          "elapsed_s": self.done * 10.0, "run": self.done,
                                          "runs": TOTAL, "readings": self.done,
                                          "readings_total": TOTAL, "step": "sample"})
                if self.done == TOTAL:
                    self.state = "finished"
                    self.journal("finish", "every run committed")
                    self.publish("state", {"state": "finished", "reason": ""})

    def confirm(self, prompt_id):
        with self.lock:
            if not self.prompt:
                return 409, {"code": "invalid_state", "message": "no pending prompt"}
            if prompt_id not in (None, self.prompt["id"]):
                return 404, {"code": "not_found", "message": f"no prompt '{prompt_id}'"}
            self.prompt = None
            self.journal("confirm", "confirmed by alice")
            return 200, None

    def csv(self):
        # The header's columns in another order than write_raw_csv's: docs/metrology.md "Raw data CSV" allows any.
        lines = [f"# gyrocal raw readings: session {SESSION}",
                 "gyro_deg,item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts"]
        with self.lock:
            for r in self.readings:
                e = r["item"] == "E"
                lines.append(",".join([repr(r["gyro_deg"]), r["item"], "1" if e else "",
                                       "60" if e else "", "up" if e else "",
                                       repr(r["point_deg"]) if e else "", repr(r["t_s"]),
                                       repr(r["table_deg"]) if e else "", ""]))
        return "\n".join(lines) + "\n"


class Handler(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    server_version = "fake-gyrocald"

    def log_message(self, fmt, *args):  # quiet: the test prints what matters
        self.server.requests.append(self.path)

    def send(self, code, body, ctype="application/json", extra=None):
        data = body if isinstance(body, bytes) else (
            json.dumps(body).encode() if ctype == "application/json" else body.encode())
        self.send_response(code)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(data)))
        self.send_header("Cache-Control", "no-store")
        for k, v in (extra or {}).items():
            self.send_header(k, v)
        self.end_headers()
        self.wfile.write(data)

    def error(self, code, ecode, message, extra=None):
        self.send(code, {"ok": False, "error": {"code": ecode, "message": message}}, extra=extra)

    def token(self, need):
        """The token's (name, scope, operator), or None once the refusal is sent."""
        auth = self.headers.get("Authorization", "")
        tok = auth[7:] if auth.startswith("Bearer ") else None
        if tok not in TOKENS:
            self.error(401, "unauthorized", "no token, or an unknown one",
                       {"WWW-Authenticate": "Bearer"})
            return None
        name, scope, _ = TOKENS[tok]
        rank = {"view": 0, "control": 1, "admin": 2}
        if rank[scope] < rank[need]:
            self.error(403, "forbidden",
                       f"token '{name}' has scope {scope}; this request needs {need}")
            return None
        return TOKENS[tok]

    def do_GET(self):
        url = urllib.parse.urlsplit(self.path)
        path, script = url.path, self.server.script
        if path == "/":
            with open(self.server.page, "rb") as f:
                return self.send(200, f.read(), "text/html; charset=utf-8")
        if path == "/healthz":
            return self.send(200, {"ok": True})
        if not path.startswith("/api/v1/"):
            return self.error(404, "not_found", f"no route {path}")
        if not self.token("view"):
            return None
        if path == "/api/v1/events":
            return self.events()
        if path == "/api/v1/stations":
            return self.send(200, {"ok": True, "stations": [
                {"name": "sim", "file": "/etc/gyrocal/stations/sim.yaml", "online": True,
                 "reason": "", "session": SESSION if script.state == "running" else None},
                {"name": HOSTILE_STATION, "file": "/etc/gyrocal/stations/x.yaml",
                 "online": False, "reason": "no such device", "session": None}]})
        if path == "/api/v1/sessions":
            base = {"station": "sim", "procedure": "test/dashboard.yaml",
                    "instrument_model": "FOG-1", "instrument_serial": "SN42",
                    "operator": "alice"}
            return self.send(200, {"ok": True, "sessions": [
                dict(base, id=OLD_SESSION, state="finished", created_at="2026-01-04T09:00:00Z",
                     updated_at="2026-01-04T17:00:00Z"),
                dict(base, id=SESSION, state=script.state, created_at="2026-01-05T10:00:00Z",
                     updated_at="2026-01-05T10:00:00Z")]})
        if path == "/api/v1/status":
            live = [script.status()] if script.state == "running" else []
            return self.send(200, {"ok": True, "sessions": live})
        parts = path.split("/")  # ['', 'api', 'v1', 'sessions', id, tail?]
        if len(parts) >= 5 and parts[3] == "sessions":
            sid = urllib.parse.unquote(parts[4])
            tail = parts[5] if len(parts) > 5 else ""
            if sid not in (SESSION, OLD_SESSION):
                return self.error(404, "not_found", f"no session '{sid}'")
            if sid == OLD_SESSION:
                if tail == "raw.csv":
                    return self.send(200, "item,repeat,rate_deg_s,pointing,point_deg,t_s,"
                                          "table_deg,gyro_counts,gyro_deg\n", "text/csv")
                if tail == "status":
                    return self.send(200, {"ok": True, "session": {
                        "id": OLD_SESSION, "state": "finished", "reason": "",
                        "readings": {"committed": 0, "total": None}, "run": None,
                        "prompt": None, "suspenders": [], "environment": None}})
                return self.send(200, {"ok": True, "session": {"id": OLD_SESSION},
                                       "events": []})
            if tail == "status":
                return self.send(200, {"ok": True, "session": script.status()})
            if tail == "raw.csv":
                return self.send(200, script.csv(), "text/csv")
            if tail == "":
                with script.lock:
                    events = [dict(e) for e in script.events]
                return self.send(200, {"ok": True, "session": {
                    "id": SESSION, "station": "sim", "procedure": "test/dashboard.yaml",
                    "instrument_model": "FOG-1", "instrument_serial": "SN42",
                    "operator": "alice"}, "events": events})
        return self.error(404, "not_found", f"no route {path}")

    def do_POST(self):
        path = urllib.parse.urlsplit(self.path).path
        length = int(self.headers.get("Content-Length") or 0)
        body = self.rfile.read(length) if length else b""
        parts = path.split("/")
        if len(parts) != 6 or parts[3] != "sessions" or parts[5] not in (
                "pause", "resume", "abort", "confirm"):
            return self.error(404, "not_found", f"no route {path}")
        if not self.token("control"):
            return None
        try:
            req = json.loads(body or b"{}")
            if not isinstance(req, dict):
                raise ValueError("not an object")
        except ValueError as e:
            return self.error(400, "bad_request", f"body: {e}")
        if urllib.parse.unquote(parts[4]) != SESSION:
            return self.error(404, "not_found", f"no session '{parts[4]}'")
        if parts[5] != "confirm":
            return self.error(409, "invalid_state", "the fake does not pause, resume or abort")
        code, err = self.server.script.confirm(req.get("prompt_id"))
        if err:
            return self.error(code, err["code"], err["message"])
        return self.send(200, {"ok": True, "session": SESSION, "state": "running"})

    def events(self):
        """docs/console.md "Events": `event: KIND`, `data: LINE`, a blank line; `: keep-alive` comments."""
        script = self.server.script
        q = queue.Queue()
        with script.lock:
            script.subscribers.append(q)
            script.streams_opened += 1
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        try:
            self.wfile.write(b": keep-alive\n\n")
            self.wfile.flush()
            while not script.stop.is_set():
                try:
                    item = q.get(timeout=1.0)
                except queue.Empty:
                    self.wfile.write(b": keep-alive\n\n")
                    self.wfile.flush()
                    continue
                if item is None:
                    break
                kind, line = item
                self.wfile.write(f"event: {kind}\ndata: {line}\n\n".encode())
                self.wfile.flush()
        except OSError:
            pass
        finally:
            with script.lock:
                script.subscribers.remove(q)


class FakeConsole:
    """The stand-in server on 127.0.0.1, its script on a thread; close() stops both."""

    def __init__(self, page, tick=0.4, port=0):
        self.script = Script(tick)
        self.httpd = ThreadingHTTPServer(("127.0.0.1", port), Handler)
        self.httpd.daemon_threads = True
        self.httpd.page = page
        self.httpd.script = self.script
        self.httpd.requests = []
        self.port = self.httpd.server_address[1]
        self.url = f"http://127.0.0.1:{self.port}"
        self.threads = [threading.Thread(target=self.httpd.serve_forever, daemon=True),
                        threading.Thread(target=self.script.run, daemon=True)]
        for t in self.threads:
            t.start()

    def close(self):
        self.script.stop.set()
        self.httpd.shutdown()
        self.httpd.server_close()


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("page")
    p.add_argument("--port", type=int, default=8470)
    p.add_argument("--tick", type=float, default=1.0)
    a = p.parse_args()
    fake = FakeConsole(a.page, a.tick, a.port)
    print(f"{fake.url}/#token={CONTROL_TOKEN}\n{fake.url}/#token={VIEW_TOKEN}", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        fake.close()


if __name__ == "__main__":
    main()
