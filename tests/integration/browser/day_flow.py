"""A day's work on the dashboard (issue 25), after the watch and the confirm: pause and resume, the
finished results table against results.json, the draft PDF and DCC downloaded and equal to the
API's bytes, issue with a signatory's token (the number shown before confirming is the one
issued), an amendment, refusals in plain words in view at 360 px, a view token that sees no
control, a past session found by its instrument serial among 200 with the other filters and
paging, and the language switch. Every control here is reached with Tab and operated with Enter
or Space (a11y.py checks each one's focus ring); contrast is measured at WCAG AA in the states
that show most text, in both languages.

Two passes: a desktop one (the window at 1280 px; screenshots of each state at 1280 px and
360 px) and a phone one (the whole session at 360 × 740 with mobile emulation throughout;
screenshots at 360 px). Screenshots go to OUTDIR as day-STATE-WIDTH.png / phone-STATE-360.png."""

import os
import time

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

import a11y
from a11y import check, press, tab_to, type_into


def wait(driver, seconds, what, predicate):
    try:
        return WebDriverWait(driver, seconds, poll_frequency=0.1).until(lambda d: predicate(d))
    except Exception as e:
        raise AssertionError(f"timed out after {seconds} s waiting for {what}") from e


class Pass:
    """How a pass looks at the page: the desktop window, or a 360 px phone throughout."""

    def __init__(self, driver, outdir, screenshot, on_phone):
        self.driver, self.outdir, self.screenshot, self.on_phone = driver, outdir, screenshot, \
            on_phone
        self.prefix = "phone" if on_phone else "day"

    def phone(self, on):
        phone(self.driver, on or self.on_phone)

    def shots(self, name):
        # The phone pass shows every state at 360 px; the desktop's at 1280 px.
        widths = (360,) if self.on_phone else (1280,)
        for width in widths:
            self.screenshot(self.driver, width,
                            os.path.join(self.outdir, f"{self.prefix}-{name}-{width}.png"))
        self.phone(False)  # screenshot() leaves the window as it was at start


def phone(driver, on):
    """A 360 × 740 phone, or the window back."""
    if on:
        driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
            "width": 360, "height": 740, "deviceScaleFactor": 1, "mobile": True})
        time.sleep(0.3)
    else:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})


def in_view(driver, element_id):
    """The element's box and the viewport's height: in view when inside it (the page scrolled
    it there itself: nothing here scrolls)."""
    r = driver.execute_script(
        "var r = document.getElementById(arguments[0]).getBoundingClientRect();"
        "var h = window.visualViewport ? window.visualViewport.height : window.innerHeight;"
        "return [r.top, r.bottom, h];", element_id)
    return r[1] > r[0] and r[0] >= 0 and r[1] <= r[2] + 1, r


def use_token(driver, token):
    if not driver.execute_script("return document.getElementById('token-box').open"):
        press(driver, "token-toggle")
    type_into(driver, "token-input", token)
    ActionChains(driver).send_keys(Keys.ENTER).perform()
    wait(driver, 15, "the new token in use", lambda d: d.execute_script(
        "return sessionStorage.getItem('gyrocal.token')") == token and
        d.find_element(By.ID, "conn").get_attribute("data-state") == "live")


def results_rows(driver):
    return driver.execute_script(
        "return Array.from(document.querySelectorAll('#results-table tbody tr')).map("
        "function (r) { return [r.dataset.item, r.querySelector('.v').dataset.value,"
        " r.querySelector('.u').dataset.u, r.querySelector('.st').textContent]; })")



def download(driver, api, session, downloads, button, key, kind):
    """The document a Download button saves, which must be the API's bytes."""
    for f in os.listdir(downloads):
        os.unlink(os.path.join(downloads, f))
    press(driver, button, key)
    name = driver.execute_script(
        "var n = document.getElementById('cert-status').dataset.number;"
        "return (n || 'draft-' + arguments[0]) + '.' + arguments[1]", session, kind)
    path = os.path.join(downloads, name)
    wait(driver, 30, f"{name} downloaded", lambda d: os.path.exists(path))
    time.sleep(0.3)  # Chromium renames the finished download into place; let it close
    with open(path, "rb") as f:
        got = f.read()
    code, want = api.request("GET", f"/api/v1/sessions/{session}/certificate.{kind}")
    check(code == 200 and got == want, f"the downloaded {name} ({len(got)} bytes) is not the "
                                       f"API's ({code}, {len(want)} bytes)")
    return got


def day(driver, api, base, session, tokens, outdir, screenshot, seeded, on_phone=False):
    """The page holds the control token and shows `session` running after its prompt.
    seeded: the journal's past sessions (past-000 …). on_phone: the whole pass at 360 × 740."""
    p = Pass(driver, outdir, screenshot, on_phone)
    p.phone(False)
    # Pause (now on the desktop, at the run's end on the phone), then resume: Tab and Enter.
    wait(driver, 15, "the controls", lambda d: d.find_element(By.ID, "controls").is_displayed())
    press(driver, "pause" if on_phone else "pause-now")
    wait(driver, 30, "paused", lambda d: api.status(session)["state"] == "paused")
    wait(driver, 15, "Resume offered", lambda d: d.find_element(By.ID, "resume").is_displayed())
    tab_to(driver, "resume")
    p.shots("paused-focus-resume")
    press(driver, "resume", "space")
    wait(driver, 30, "running again", lambda d: api.status(session)["state"] in ("running",
                                                                               "finished"))
    print(f"{p.prefix}: paused ({'at the run end' if on_phone else 'now'}) and resumed, "
          "by keyboard")
    if on_phone:  # while it runs to its end (the desktop pass searched before its prompt)
        past_serial(driver, p)

    # Finished: the results table is results.json's items, value for value.
    wait(driver, 120, "finished", lambda d: api.status(session)["state"] == "finished")
    code, body = api.json("GET", f"/api/v1/sessions/{session}/results")
    check(code == 200 and body["ok"], f"results: {code}")
    want = [i for i in body["results"]["items"] if i["value"] is not None]
    check(want, "the finished session has no computed item")
    wait(driver, 30, "the results table", lambda d: len(results_rows(d)) == len(want))
    rows = results_rows(driver)
    for item, row in zip(want, rows):
        check(row[0] == item["id"], f"row {row} for item {item['id']}")
        check(float(row[1]) == item["value"], f"{item['id']}: shown {row[1]}, results {item['value']}")
        if item["U"] is not None:
            check(float(row[2]) == item["U"], f"{item['id']}: U shown {row[2]}, results {item['U']}")
        check(row[3] in (item["statement_en"], item["statement_zh"]),
              f"{item['id']}: statement {row[3]!r}")
    print(f"{p.prefix}: results table: {len(rows)} items equal to results.json: "
          + ", ".join(f"{r[0]}={r[1]}" for r in rows))
    wait(driver, 15, "draft ready", lambda d: "draft" in d.find_element(By.ID, "cert-status").text)
    p.shots("finished-results")
    a11y.check_contrast(driver, f"{p.prefix} finished, en")
    if on_phone:  # one column: the reading order is top to bottom
        order = a11y.check_tab_order(driver, f"{p.prefix} finished")
        check(order[:2] == ["lang", "token-toggle"] and "cert-pdf" in order and
              order.index("cert-pdf") < order.index("f-serial"),
              f"{p.prefix}: tab stops {order}")

    # The draft's PDF (Enter) and DCC (Space), downloaded through the page: the API's bytes.
    downloads = os.path.join(outdir, "downloads")
    os.makedirs(downloads, exist_ok=True)
    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": downloads})
    draft = download(driver, api, session, downloads, "cert-pdf", "enter", "pdf")
    xml = download(driver, api, session, downloads, "cert-xml", "space", "xml")
    print(f"{p.prefix}: draft PDF ({len(draft)} bytes) and DCC ({len(xml)} bytes) downloaded, "
          "equal to the API's")

    # A view token sees no control and no Issue.
    use_token(driver, tokens["view"])
    time.sleep(1)
    check(not driver.find_element(By.ID, "controls").is_displayed(), "a view token sees controls")
    check(not driver.find_element(By.ID, "issue-box").is_displayed(), "a view token sees Issue")
    p.shots("view-token")

    issued = issue_and_amend(driver, api, session, tokens, p, draft)
    past_open(driver, p, seeded)

    if not on_phone:
        # The page in Chinese, by its switch (Space), measured again; then back (Enter).
        press(driver, "lang", "space")
        wait(driver, 5, "zh", lambda d: d.execute_script("return document.documentElement.lang")
             == "zh-CN")
        check(driver.find_element(By.ID, "h-results").text == "校准结果（附录B）",
              "not in Chinese")
        p.shots("zh")
        a11y.check_contrast(driver, f"{p.prefix} past session, zh")
        press(driver, "lang")
        wait(driver, 5, "en", lambda d: d.execute_script("return document.documentElement.lang")
             == "en")
    # Nothing but the page's own origin was asked for, over the whole day.
    names = driver.execute_script(
        "return performance.getEntriesByType('resource').map(function (e) { return e.name; })")
    others = [n for n in names if not n.startswith(base + "/")]
    check(not others, f"{p.prefix}: requests to other origins: {others}")
    print(f"{p.prefix}: {len(names)} requests, all to {base}")
    return issued


def issue_and_amend(driver, api, session, tokens, p, draft):
    """The signatory's token: the number shown before confirming is the one issued; a second
    Issue refused in view; a correction replacing the first, with its reason (an amendment on
    the desktop, a substitution on the phone)."""
    use_token(driver, tokens["issue"])
    wait(driver, 15, "Issue offered", lambda d: d.find_element(By.ID, "issue").is_displayed())
    # Asked, then cancelled: nothing issued.
    press(driver, "issue")
    wait(driver, 15, "the question", lambda d: d.find_element(By.ID, "issue-ask").is_displayed())
    press(driver, "issue-no", "space")
    wait(driver, 5, "the question gone", lambda d: not d.find_element(
         By.ID, "issue-ask").is_displayed())
    code, show = api.json("GET", f"/api/v1/sessions/{session}")
    check(code == 200 and show["certificates"] == [], f"Cancel issued: {show['certificates']}")
    press(driver, "issue")
    wait(driver, 15, "the number shown", lambda d: d.find_element(By.ID, "issue-ask")
         .is_displayed() and d.find_element(By.ID, "issue-number").text)
    shown = driver.find_element(By.ID, "issue-number").text
    p.shots("issue-ask")
    press(driver, "issue-yes")
    wait(driver, 30, "issued", lambda d: d.find_element(By.ID, "cert-status")
         .get_attribute("data-number") == shown)
    code, show = api.json("GET", f"/api/v1/sessions/{session}")
    issued = show["certificates"][-1]["number"]
    check(issued == shown, f"shown {shown} before confirming, issued {issued}")
    check(f"issued as {issued}" in driver.find_element(By.ID, "cert-status").text,
          "the page does not say issued as …")
    code, pdf = api.request("GET", f"/api/v1/sessions/{session}/certificate.pdf")
    check(code == 200 and pdf != draft, "the frozen PDF is the draft's")
    p.shots("issued")
    print(f"{p.prefix}: issued as {issued}, the number shown before confirming")

    # Issue again without an amendment: refused in plain words, brought into view by the page
    # itself (on the phone pass at 360 px).
    driver.execute_script("document.getElementById('issue').hidden = false")  # an old page's
    press(driver, "issue")
    out = driver.find_element(By.ID, "issue-result")
    wait(driver, 15, "the refusal", lambda d: out.get_attribute("data-outcome") == "refused")
    time.sleep(0.3)
    seen, box = in_view(driver, "issue-result")
    check(seen, f"the refusal is not in view: top, bottom, viewport {box}")
    if p.on_phone:
        driver.save_screenshot(os.path.join(p.outdir, f"{p.prefix}-refused-360.png"))
        a11y.check_contrast(driver, f"{p.prefix} refused issue at 360 px, en")
    print(f"{p.prefix}: second issue refused, in view {box}: {out.text!r}")

    # The amendment: replaces the first, with its reason.
    driver.execute_script("document.getElementById('issue').hidden = true")
    press(driver, "amend-toggle")
    kind = "substitution" if p.on_phone else "amendment"
    if p.on_phone:  # the second of the two kinds, by ArrowDown in its field
        tab_to(driver, "amend-kind")
        ActionChains(driver).send_keys(Keys.ARROW_DOWN).perform()
        check(driver.execute_script("return document.getElementById('amend-kind').value")
              == kind, "the correction's kind did not take the key")
    type_into(driver, "amend-reason", "customer address corrected")
    press(driver, "amend-go", "space")
    wait(driver, 15, "the amendment's number", lambda d: d.find_element(
        By.ID, "issue-ask").is_displayed())
    amended = driver.find_element(By.ID, "issue-number").text
    check(amended != issued, f"the amendment takes {amended}, the first's number")
    press(driver, "issue-yes")
    wait(driver, 30, "amended", lambda d: d.find_element(By.ID, "cert-status")
         .get_attribute("data-number") == amended)
    code, show = api.json("GET", f"/api/v1/sessions/{session}")
    last = show["certificates"][-1]
    check((last["number"], last["replaces"], last["correction"], last["reason"]) ==
          (amended, issued, kind, "customer address corrected"), f"{kind}: {last}")
    check(f"replaces {issued}" in driver.find_element(By.ID, "cert-status").text,
          "the page does not say what the amendment replaces")
    p.shots("amended")
    print(f"{p.prefix}: {kind} {amended} replaces {issued}")
    return issued


def past_ids(driver):
    return [b.get_attribute("data-session")
            for b in driver.find_elements(By.CSS_SELECTOR, "#past button[data-session]")]


def past_total(driver):
    return driver.find_element(By.ID, "past-count").get_attribute("data-total")


def search(driver, want_total, what):
    """Submit the filters with Enter on Search, and wait for `want_total` found."""
    press(driver, "past-search")
    try:
        wait(driver, 15, what, lambda d: past_total(d) == str(want_total))
    except AssertionError as e:
        fields = driver.execute_script(
            "return ['f-serial', 'f-customer', 'f-station', 'f-state', 'f-date'].map("
            "function (i) { return document.getElementById(i).value; })")
        raise AssertionError(f"{e}: filters {fields}, found {past_total(driver)}") from None


def past_serial(driver, p):
    """One serial among the seeded 200 (seed_journal.cpp: past-NNN has serial PAST-NNN)."""
    a11y.clear_field(driver, "f-serial")
    ActionChains(driver).send_keys("PAST-137", Keys.ENTER).perform()  # Enter submits
    wait(driver, 15, "one past session found", lambda d: past_total(d) == "1")
    check(past_ids(driver) == ["past-137"], f"found {past_ids(driver)}")
    tab_to(driver, "f-serial")
    p.shots("past-found")
    print(f"{p.prefix}: past sessions: PAST-137 found by its serial")


def past_search(driver, session, p, seeded, newer):
    """The serial, the other filters and the pages (seed_journal.cpp: past-NNN has serial
    PAST-NNN, customer Acme Optics for even NNN and Borealis for odd, station bench-a, created
    2025-12-01, the higher NNN the newer). newer: the sessions this test started, all newer
    than the seeded ones."""
    past_serial(driver, p)
    # "PAST-13" is PAST-130 … 139; Borealis keeps the odd five; the state (ArrowDown from "any"
    # is "finished"), the station and the date keep them all.
    a11y.clear_field(driver, "f-serial")
    ActionChains(driver).send_keys("PAST-13").perform()
    type_into(driver, "f-customer", "Borealis")
    type_into(driver, "f-station", "bench-a")
    tab_to(driver, "f-state")
    ActionChains(driver).send_keys(Keys.ARROW_DOWN).perform()
    type_into(driver, "f-date", "12012025")  # the en-US field: month, day, year
    check(driver.execute_script("return [document.getElementById('f-state').value,"
                                "document.getElementById('f-date').value]") ==
          ["finished", "2025-12-01"], "the state and date fields did not take the keys")
    search(driver, 5, "five Borealis sessions of PAST-13x")
    check(past_ids(driver) == ["past-139", "past-137", "past-135", "past-133", "past-131"],
          f"PAST-13, Borealis, finished, bench-a, 2025-12-01: found {past_ids(driver)}")
    # Every session, filters cleared: page 2 starts `20 - newer` past the newest seeded one.
    for f in ("f-serial", "f-customer", "f-station"):
        a11y.clear_field(driver, f)
    # A date field is three parts (month, day, year), each cleared in turn: one left filled is
    # an invalid date, which the form's validation stops at.
    tab_to(driver, "f-date")
    ActionChains(driver).send_keys(Keys.BACKSPACE, Keys.TAB, Keys.BACKSPACE, Keys.TAB,
                                   Keys.BACKSPACE).perform()
    tab_to(driver, "f-state")
    ActionChains(driver).send_keys(Keys.ARROW_UP).perform()
    total = seeded + newer
    search(driver, total, f"{total} past sessions")
    first = past_ids(driver)[0]
    press(driver, "past-next")
    wait(driver, 15, "page 2", lambda d: d.find_element(By.ID, "past-page").text.startswith("2 /"))
    second = past_ids(driver)[0]
    want_second = f"past-{seeded - 1 - (20 - newer):03d}"
    check(first == session and second == want_second,
          f"newest first: page 1 starts {first}, page 2 {second} (want {session}, {want_second})")
    press(driver, "past-prev", "space")
    wait(driver, 15, "page 1 again", lambda d: d.find_element(By.ID, "past-page").text
         .startswith("1 /"))
    check(past_ids(driver)[0] == first, f"page 1 again starts {past_ids(driver)[:1]}")
    print(f"{p.prefix}: past sessions: PAST-13 × Borealis × finished × bench-a × 2025-12-01 "
          f"five; {total} in all, page 2 starts {second}, and back")


def past_open(driver, p, seeded):
    """A past session opened from the list, by keyboard: the same view, read-only."""
    a11y.clear_field(driver, "f-serial")
    press(driver, "past-search")  # every session, from the first page
    newest = f"past-{seeded - 1:03d}"
    target = f'#past button[data-session="{newest}"]'
    wait(driver, 15, f"{newest} listed", lambda d: d.find_elements(By.CSS_SELECTOR, target))
    press(driver, target)
    wait(driver, 15, "the past session shown", lambda d: d.find_element(
        By.ID, "session-title").text == newest)
    check("read-only" in driver.find_element(By.ID, "readonly").text, "not marked read-only")
    check(not driver.find_element(By.ID, "controls").is_displayed(), "a past session has controls")
    print(f"{p.prefix}: {newest} opened read-only")

def progress(driver):
    return float(driver.find_element(By.ID, "progress").get_attribute("aria-valuenow"))


def plotted(driver):
    return driver.execute_script(
        "return Number(document.getElementById('plot-e').dataset.points) +"
        " Number(document.getElementById('plot-bs').dataset.points)")


def phone_start(driver, api, base, session, tokens, outdir, screenshot):
    """The phone pass up to day(): `session` waits at its first prompt. At 360 × 740 from the
    first look: Confirm refused with the view token (the server's words, in view), Forget and a
    control token pasted, Confirm by keyboard, then the session watched as it runs."""
    p = Pass(driver, outdir, screenshot, True)
    p.phone(True)
    driver.get("about:blank")  # a new load: only the fragment differs from the page before
    driver.get(f"{base}/#token={tokens['view']}")
    wait(driver, 15, "the event stream", lambda d: d.find_element(By.ID, "conn")
         .get_attribute("data-state") == "live")
    wait(driver, 15, "the phone session chosen",
         lambda d: d.find_element(By.ID, "session-title").text == session)
    wait(driver, 15, "the prompt", lambda d: d.find_element(By.ID, "prompt").is_displayed())
    pending = api.status(session)["prompt"]
    check(pending is not None, "the page shows a prompt the API does not")
    # A live session: a control token would see the controls here, a view token does not.
    check(not driver.find_element(By.ID, "controls").is_displayed(), "a view token sees controls")
    press(driver, "confirm", "space")
    out = driver.find_element(By.ID, "confirm-result")
    wait(driver, 10, "Confirm refused", lambda d: out.get_attribute("data-outcome") == "refused")
    time.sleep(0.3)
    seen, box = in_view(driver, "confirm-result")
    check(seen, f"the refused Confirm is not in view at 360 px: top, bottom, viewport {box}")
    check("forbidden" in out.text, f"the refusal does not say why: {out.text!r}")
    check(api.status(session)["prompt"]["id"] == pending["id"], "the refusal cleared the prompt")
    driver.save_screenshot(os.path.join(outdir, "phone-confirm-refused-360.png"))
    a11y.check_contrast(driver, "phone refused confirm at 360 px, en")
    print(f"phone: view token's Confirm refused, in view at 360 px {box}: {out.text!r}")

    # Forget the token (the page asks for one), then the control token, all by keyboard.
    if not driver.execute_script("return document.getElementById('token-box').open"):
        press(driver, "token-toggle", "space")
    press(driver, "token-forget")
    wait(driver, 5, "the token forgotten", lambda d: d.execute_script(
        "return sessionStorage.getItem('gyrocal.token')") is None)
    use_token(driver, tokens["control"])
    wait(driver, 15, "the prompt again", lambda d: d.find_element(By.ID, "prompt").is_displayed())
    p0, n0 = progress(driver), plotted(driver)
    wait(driver, 15, "the controls", lambda d: d.find_element(By.ID, "controls").is_displayed())
    p.shots("prompt")
    press(driver, "confirm")
    wait(driver, 15, "the prompt gone", lambda d: not d.find_element(By.ID, "prompt")
         .is_displayed())
    check(api.status(session)["prompt"] is None, "the prompt is still pending after Confirm")
    wait(driver, 30, f"the progress past {p0}", lambda d: progress(d) > p0)
    wait(driver, 30, f"more than {n0} points", lambda d: plotted(d) > n0)
    p.shots("running")
    print(f"phone: confirmed by keyboard; progress past {p0} %, points past {n0}")
