"""The dashboard page in a real browser (headless Chromium through selenium), issue 13.

    dashboard_test.py fake   BUILD SOURCE OUTDIR   against fake_console.py (docs/console.md contract only)
    dashboard_test.py daemon BUILD SOURCE OUTDIR   against gyrocald's own HTTP front
    dashboard_test.py er     BUILD SOURCE OUTDIR   er_flow.py alone (the daemon mode's last part)

It checks what docs/console.md "The dashboard" promises: the token taken from #token=… and cleared from
the address, the progress advancing (aria-valuenow rises between two looks), points plotted as
readings arrive, Confirm refused with a view token (the server's message shown, the prompt
still pending by the API) and answered with a control token (the prompt gone, the session going
on), the page under 150 kB, no request to another origin, one column without horizontal scroll
at 360 px; it writes screenshots at 360 px and 1280 px to OUTDIR and prints their paths.
The daemon mode goes on with a day's work (issue 25) at 1280 px and again on a 360 px phone
(day_flow.py), then the points' Eᵢ and Rᵢ and an abort (er_flow.py), all by keyboard with the
focus rings and the contrast measured (a11y.py).
Exit 77 (ctest: skipped) when the browser is missing, with why (scripts/test installs it).

Every wait is bounded (WebDriverWait, urllib timeouts)."""

import json
import os
import shutil
import subprocess
import sys
import time
import urllib.error
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
SKIP = 77
CHROMEDRIVER = "/usr/bin/chromedriver"
PAGE_LIMIT_BYTES = 150 * 1000  # docs/console.md "The dashboard": under 150 kB (issue 25)

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
except ImportError as e:  # a machine without python3-selenium
    print(f"SKIP: selenium is not installed ({e}); apt-get install python3-selenium")
    sys.exit(SKIP)
import a11y  # noqa: E402 (after the skip: it needs selenium)
import day_flow  # noqa: E402


def check(cond, what):
    if not cond:
        raise AssertionError(what)


class Api:
    """Direct requests to the server under test, to check what the page claims."""

    def __init__(self, base, token):
        self.base, self.token = base, token

    def request(self, method, path, body=None, token=None):
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.base + path, data=data, method=method)
        req.add_header("Authorization", "Bearer " + (token or self.token))
        if data is not None:
            req.add_header("Content-Type", "application/json")
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.read()

    def json(self, method, path, body=None, token=None):
        code, data = self.request(method, path, body, token)
        return code, json.loads(data)

    def status(self, session):
        code, body = self.json("GET", f"/api/v1/sessions/{session}/status")
        check(code == 200 and body["ok"], f"status: {code} {body}")
        return body["session"]


def browser():
    if not os.access(CHROMEDRIVER, os.X_OK) or not shutil.which("chromium"):
        print("SKIP: chromium or chromium-driver is not installed")
        sys.exit(SKIP)
    opts = webdriver.ChromeOptions()
    # en-US: the page's default language, and the date field's month/day/year order that
    # day_flow.py types into.
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1280,900", "--force-device-scale-factor=1", "--lang=en-US"):
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(20)
    driver.set_script_timeout(10)
    return driver


def points(driver, plot):
    """The points a plot shows: its data-points, checked against its <circle> count."""
    return driver.execute_script(
        "var b = document.getElementById(arguments[0]);"
        "var n = Number(b.dataset.points), c = b.querySelectorAll('svg circle').length;"
        "return n === c ? n : -1;", plot)


def progress(driver):
    return float(driver.find_element(By.ID, "progress").get_attribute("aria-valuenow"))


def wait(driver, seconds, what, predicate):
    try:
        return WebDriverWait(driver, seconds, poll_frequency=0.1).until(lambda d: predicate(d))
    except Exception as e:
        state = driver.execute_script(
            "return {conn: document.getElementById('conn').textContent,"
            " state: document.getElementById('state').textContent,"
            " progress: document.getElementById('progress').getAttribute('aria-valuenow'),"
            " e: document.getElementById('plot-e').dataset.points,"
            " bs: document.getElementById('plot-bs').dataset.points,"
            " prompt: !document.getElementById('prompt').hidden,"
            " result: document.getElementById('confirm-result').textContent}")
        raise AssertionError(f"timed out after {seconds} s waiting for {what}; page: {state}") \
            from e


def screenshot(driver, width, path):
    """A full-page screenshot at `width` CSS px (mobile emulation below 600 px)."""
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
        "width": width, "height": 900, "deviceScaleFactor": 1, "mobile": width < 600})
    time.sleep(0.25)  # let the layout and the plots settle at the new width
    overflow = driver.execute_script(
        "return document.documentElement.scrollWidth - document.documentElement.clientWidth")
    check(overflow <= 0, f"{width} px: horizontal scroll of {overflow} px")
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
        "width": width, "height": min(height, 8000), "deviceScaleFactor": 1,
        "mobile": width < 600})
    time.sleep(0.15)
    driver.save_screenshot(path)
    driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    print(f"screenshot {width} px: {path}")


def exercise(driver, base, session, view, control, outdir, at_prompt, fake=None,
             live_step=None, while_running=None):
    """The whole check, on a session that runs, reaches a prompt and goes on after it.
    at_prompt: the (E, Bs) readings the procedure takes before its prompt, which the plots
    must hold then, none missed nor doubled (a reconnection, raw.csv and the events overlap).
    live_step: the reason's start of the journal's `step` event of the run after the prompt,
    which only the event stream can bring (show is read before it).
    while_running: what to do with the page while the session runs to its prompt."""
    api = Api(base, view)
    with urllib.request.urlopen(base + "/", timeout=10) as r:
        page = r.read()
    print(f"page: {len(page)} bytes")
    check(len(page) <= PAGE_LIMIT_BYTES, f"the page is {len(page)} bytes, over 150 kB")

    driver.get(f"{base}/#token={view}")
    wait(driver, 15, "the event stream", lambda d: d.find_element(By.ID, "conn")
         .get_attribute("data-state") == "live")
    check(driver.execute_script("return location.hash") == "",
          "the token is still in the address")
    check(driver.execute_script("return sessionStorage.getItem('gyrocal.token')") == view,
          "the token is not in sessionStorage")
    wait(driver, 15, "the live session chosen",
         lambda d: d.find_element(By.ID, "session-title").text == session)
    wait(driver, 15, "state running", lambda d: d.find_element(By.ID, "state").text.lower()
         == "running")

    p1 = progress(driver)
    wait(driver, 60, f"the progress to rise above {p1}", lambda d: progress(d) > p1)
    n1 = points(driver, "plot-e") + points(driver, "plot-bs")
    check(n1 >= 0, "a plot's data-points differ from its circles")
    wait(driver, 60, f"more than {n1} points",
         lambda d: points(d, "plot-e") + points(d, "plot-bs") > n1)
    print(f"progress rose from {p1} %, points from {n1}")
    if while_running:
        while_running()

    if fake:
        # A dropped stream is reconnected (back-off from 1 s) and the missed readings fetched.
        before = fake.script.streams_opened
        n2 = points(driver, "plot-e") + points(driver, "plot-bs")
        fake.script.drop_streams()
        wait(driver, 15, "the stream reopened", lambda d: fake.script.streams_opened > before
             and d.find_element(By.ID, "conn").get_attribute("data-state") == "live")
        wait(driver, 30, "points after the reconnection",
             lambda d: points(d, "plot-e") + points(d, "plot-bs") > n2)
        # Names are text: the hostile station's name is shown, not parsed.
        check(fake_station_shown(driver), "the HTML station name is not shown as text")
        check(not driver.execute_script("return window.pwned === 1"), "a name ran as HTML")

    # The prompt, refused with the view token.
    wait(driver, 90, "the prompt", lambda d: d.find_element(By.ID, "prompt").is_displayed())
    want_e, want_bs = at_prompt
    wait(driver, 10, f"{want_e} E and {want_bs} Bs points at the prompt",
         lambda d: (points(d, "plot-e"), points(d, "plot-bs")) == (want_e, want_bs))
    pending = api.status(session)["prompt"]
    check(pending is not None, "the page shows a prompt the API does not")
    check(driver.find_element(By.ID, "prompt-text").text == pending["text"].strip(),
          f"prompt text {driver.find_element(By.ID, 'prompt-text').text!r} vs {pending}")
    check(not driver.find_elements(By.CSS_SELECTOR, "#prompt-text *"),
          "the prompt's text was inserted as HTML")
    a11y.press(driver, "confirm")
    result = driver.find_element(By.ID, "confirm-result")
    wait(driver, 10, "Confirm refused", lambda d: result.get_attribute("data-outcome") == "refused")
    # The server's own words: what it answers the same request directly.
    code, body = api.json("POST", f"/api/v1/sessions/{session}/confirm",
                          {"prompt_id": pending["id"]})
    check(code == 403 and body["error"]["code"] == "forbidden", f"view confirm: {code} {body}")
    check(body["error"]["message"] in result.text, f"shown {result.text!r}, server said {body}")
    still = api.status(session)["prompt"]
    check(still is not None and still["id"] == pending["id"],
          f"the refused confirm cleared the prompt: {still}")
    print(f"view token refused: {result.text!r}")

    os.makedirs(outdir, exist_ok=True)
    shots = [os.path.join(outdir, "dashboard-1280.png"), os.path.join(outdir, "dashboard-360.png")]
    screenshot(driver, 1280, shots[0])
    screenshot(driver, 360, shots[1])

    # The control token, pasted in the page, by keyboard.
    day_flow.use_token(driver, control)
    wait(driver, 15, "the prompt again", lambda d: d.find_element(By.ID, "prompt").is_displayed())
    p2 = progress(driver)
    a11y.press(driver, "confirm", "space")
    wait(driver, 15, "the prompt gone", lambda d: not d.find_element(By.ID, "prompt").is_displayed())
    s = api.status(session)
    check(s["prompt"] is None or s["prompt"]["id"] != pending["id"],
          f"the prompt is still pending after Confirm: {s['prompt']}")
    check(s["state"] in ("running", "finished"), f"state after confirm: {s['state']}")
    wait(driver, 60, f"the progress past {p2} after the prompt", lambda d: progress(d) > p2)
    print(f"control token confirmed; progress went on past {p2} %")

    # The journal's events come on the stream too (docs/control-api.md "Control API": events carry the
    # journal's kinds): the confirm, and the next run's step, logged once each.
    def logged(kind, start=""):
        return driver.execute_script(
            "var kind = arguments[0], start = arguments[1];"
            "return Array.from(document.querySelectorAll('#events li.k-' + kind))"
            ".filter(function (li) { return li.querySelector('.r').textContent"
            ".indexOf(start) === 0; }).length;", kind, start)
    wait(driver, 15, "the confirm event in the log", lambda d: logged("confirm") >= 1)
    check(logged("confirm") == 1, f"the confirm is logged {logged('confirm')} times")
    if live_step:
        wait(driver, 15, f"the step event {live_step!r} in the log",
             lambda d: logged("step", live_step) >= 1)
        check(logged("step", live_step) == 1, f"{live_step!r} logged more than once")
        check(logged("start") == 1, f"the start is logged {logged('start')} times")
    print("journal events logged live: confirm" + (f", {live_step}" if live_step else ""))

    # The token travels only in Authorization: never in an address the page asked for, nor in
    # its own address (docs/console.md "Tokens", "The dashboard").
    urls = driver.execute_script(
        "return [location.href].concat(performance.getEntriesByType('resource')"
        ".map(function (e) { return e.name; }))")
    leaked = [u for u in urls if view in u or control in u]
    check(not leaked, f"a token in an address: {leaked}")

    # Nothing but the page's own origin was asked for.
    names = driver.execute_script(
        "return performance.getEntriesByType('resource').map(function (e) { return e.name; })")
    others = [n for n in names if not n.startswith(base + "/")]
    check(not others, f"requests to other origins: {others}")
    print(f"{len(names)} resource requests, all to {base}")
    return shots


def fake_station_shown(driver):
    from fake_console import HOSTILE_STATION
    text = driver.find_element(By.ID, "stations").text
    return HOSTILE_STATION in text and not driver.find_elements(By.CSS_SELECTOR, "#stations img")


def run_fake(build, source, outdir):
    sys.path.insert(0, HERE)
    import fake_console
    # The page as served: assembled from its parts by the build (cmake/AssembleDashboard.cmake).
    page = os.path.join(build, "daemon", "http", "dashboard.html")
    fake = fake_console.FakeConsole(page, tick=0.5)
    driver = None
    try:
        driver = browser()
        exercise(driver, fake.url, fake_console.SESSION, fake_console.VIEW_TOKEN,
                 fake_console.CONTROL_TOKEN, outdir,
                 (fake_console.E_BEFORE, fake_console.BS_COUNT), fake)
        # No token: the API says 401 with WWW-Authenticate, and the page asks for one.
        req = urllib.request.Request(fake.url + "/api/v1/status")
        try:
            urllib.request.urlopen(req, timeout=10)
            raise AssertionError("no token: not refused")
        except urllib.error.HTTPError as e:
            check(e.code == 401 and e.headers.get("WWW-Authenticate") == "Bearer",
                  f"no token: {e.code} {dict(e.headers)}")
    finally:
        if driver:
            driver.quit()
        fake.close()


# A session of tens of seconds at sim_speed SPEED: E runs, a Bs series, the prompt, E runs.
# `gyrocal validate` plans it at 97 s of station time to the prompt; at SPEED 4, 24 s of real
# time before the prompt and 16 s after it (five short E runs: room to pause and resume on a
# loaded machine).
DASHBOARD_PROCEDURE = """\
procedure: dashboard
spec_clause: "7.4"
title: Dashboard test - E readings, a Bs series, a prompt, more E readings
requires: { axis: up }
steps:
  - for_each:
      var: stop
      values: [30 deg, 60 deg, 90 deg, 120 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - settle: 2 s
        - sample: { item: E, point: $stop, average: 1 s }
        - dwell: 10 s
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - sample: { item: Bs, average: 1 s }
      - repeat:
          count: 5
          steps:
            - dwell: 5 s
            - sample: { item: Bs, average: 1 s }
  - prompt: "Check the instrument's display, then confirm"
  - for_each:
      var: stop
      values: [150 deg, 180 deg, 210 deg, 240 deg, 270 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - settle: 2 s
        - sample: { item: E, point: $stop, average: 1 s }
        - dwell: 3 s
analysis:
  items: [Bs]
"""
# The phone pass's session (issue 25: "a whole session at 360 px"): its prompt comes first, so
# it waits there, at no station time, until the phone's page has been refused and has
# confirmed; then 58 s of station time (`gyrocal validate`; 14 s at SPEED 4) to watch, pause
# and resume.
PHONE_PROCEDURE = """\
procedure: dashboard-phone
spec_clause: "7.4"
title: Dashboard test at 360 px - a prompt, then E readings and a Bs series
requires: { axis: up }
steps:
  - prompt: "Mount the instrument upright, then confirm"
  - for_each:
      var: stop
      values: [30 deg, 60 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - settle: 2 s
        - sample: { item: E, point: $stop, average: 1 s }
        - dwell: 3 s
  - run:
      - move_to: { angle: 0 deg, rate: 60 deg/s }
      - zero: [turntable, gyro]
      - sample: { item: Bs, average: 1 s }
      - repeat:
          count: 3
          steps:
            - dwell: 2 s
            - sample: { item: Bs, average: 1 s }
  - for_each:
      var: stop
      values: [90 deg, 120 deg, 150 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - settle: 2 s
        - sample: { item: E, point: $stop, average: 1 s }
        - dwell: 3 s
analysis:
  items: [Bs]
"""
SPEED = 4
SEEDED = 200  # past sessions in the journal (issue 25: one found by its serial among 200)


def run_daemon(build, source, outdir):
    sys.path.insert(0, os.path.join(source, "tests", "integration", "daemon"))
    sys.path.insert(0, HERE)
    from daemon_harness import Daemon
    import day_flow
    lab = os.path.join(source, "config", "laboratory.yaml")  # signatories Li Wei, Anna Schmidt
    d = Daemon(build, source, speed=SPEED,
               extra_procedures={"test/dashboard.yaml": DASHBOARD_PROCEDURE,
                                 "test/dashboard-phone.yaml": PHONE_PROCEDURE},
               extra_config=f"http: {{listen: '127.0.0.1:0'}}\nlaboratory: {lab}\n")
    driver = None
    closed = False
    # This run's screenshots only (a state renamed or gone leaves no stale picture behind).
    if os.path.isdir(outdir):
        for f in os.listdir(outdir):
            if f.endswith(".png"):
                os.unlink(os.path.join(outdir, f))
    try:
        # 200 past sessions, by the journal's own API (seed_journal.cpp), before the daemon opens it.
        seed = os.path.join(build, "tests", "integration", "browser", "gyrocal_seed_journal")
        subprocess.run([seed, d.database, str(SEEDED)], check=True, timeout=60)
        d.start()
        port = d.http_port()
        tokens = {"view": d.create_token("viewer", "view"),
                  "control": d.create_token("alice", "control"),
                  "issue": d.create_token("li", "issue", "Li Wei")}
        # Only a signatory of the laboratory file may hold an issue token, and the refusal says so.
        r = d.cli("token", "create", "--name", "m", "--scope", "issue", "--operator", "Mallory",
                  check=False)
        check(r.returncode != 0 and "not one in" in r.stderr and "Li Wei" in r.stderr,
              f"an issue token for a non-signatory: exit {r.returncode}, {r.stderr!r}")
        print(f"issue token for Mallory refused: {r.stderr.strip()!r}")
        base = f"http://127.0.0.1:{port}"
        deadline = time.time() + 10
        while True:
            try:
                with urllib.request.urlopen(base + "/healthz", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                if time.time() > deadline:
                    raise AssertionError(f"no HTTP on {base}; log: {d.log_text()}")
                time.sleep(0.1)
        driver = browser()  # first: Chromium's start-up must not eat the time before the prompt
        session = d.start_session("test/dashboard")
        # DASHBOARD_PROCEDURE: four E runs (one reading each), then one Bs run of 1 + 5
        # readings, before its prompt.
        t0 = time.time()
        # The past sessions are searched while the session runs to its prompt.
        shots = day_flow.Pass(driver, outdir, screenshot, False)
        exercise(driver, base, session, tokens["view"], tokens["control"], outdir, (4, 6),
                 while_running=lambda: day_flow.past_search(driver, session, shots, SEEDED, 1))
        day_flow.day(driver, Api(base, tokens["view"]), base, session, tokens, outdir,
                     screenshot, SEEDED)
        t1 = time.time()
        # The same day on a phone, from the first look to the amendment (issue 25).
        phone_session = d.start_session("test/dashboard-phone")
        api = Api(base, tokens["view"])
        day_flow.phone_start(driver, api, base, phone_session, tokens, outdir, screenshot)
        day_flow.day(driver, api, base, phone_session, tokens, outdir, screenshot, SEEDED,
                     on_phone=True)
        t2 = time.time()
        print(f"desktop pass {t1 - t0:.1f} s, phone pass {t2 - t1:.1f} s")
        log = d.log_text(tail=None)
        check(tokens["view"] not in log and tokens["control"] not in log,
              "a token is in the daemon's log")
        closed = True
        d.close()
        # The points' Eᵢ and Rᵢ and a real abort, on a daemon in virtual time (er_flow.py).
        run_er(build, source, outdir, driver)
    finally:
        if driver:
            driver.quit()
        if not closed:
            d.close()


def run_er(build, source, outdir, driver=None):
    """er_flow.py alone (its own daemon in virtual time): the points table, contrast, abort."""
    sys.path.insert(0, os.path.join(source, "tests", "integration", "daemon"))
    sys.path.insert(0, HERE)
    from daemon_harness import Daemon
    import er_flow
    own = driver is None
    driver = driver or browser()
    try:
        took = er_flow.run(build, source, Daemon, Api, driver, outdir, screenshot)
        print(f"E and R session, contrast and abort: {took:.1f} s")
    finally:
        if own:
            driver.quit()


def main():
    if len(sys.argv) != 5 or sys.argv[1] not in ("fake", "daemon", "er"):
        print(__doc__)
        return 2
    mode, build, source, outdir = sys.argv[1:]
    run = {"fake": run_fake, "daemon": run_daemon, "er": run_er}[mode]
    run(build, source, os.path.abspath(outdir))
    print(f"dashboard ({mode}): OK")
    return 0


if __name__ == "__main__":
    sys.exit(main())
