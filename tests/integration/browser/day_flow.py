"""A day's work on the dashboard (issue 25), after dashboard_test.py's watch-and-confirm: pause and
resume, the finished results table against results.json, the draft PDF downloaded and equal to
the API's bytes, issue with a signatory's token (the number shown before confirming is the one
issued), an amendment, refusals in plain words in view at 360 px, a view token that sees no
control, and a past session found by its instrument serial among 200 with paging. Every control
here is reached with Tab and pressed with Enter; screenshots of each state at 1280 px and 360 px
go to OUTDIR."""

import json
import os
import time
import urllib.request

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def wait(driver, seconds, what, predicate):
    try:
        return WebDriverWait(driver, seconds, poll_frequency=0.1).until(lambda d: predicate(d))
    except Exception as e:
        raise AssertionError(f"timed out after {seconds} s waiting for {what}") from e


def active_id(driver):
    return driver.execute_script("var a = document.activeElement; return a ? a.id : ''")


def tab_to(driver, element_id, limit=200):
    """Tab (forwards) until `element_id` has the focus, as a keyboard user would, and check its
    focus ring is drawn (WCAG 2.4.7). Starts from the page's top so the order is the page's."""
    # Focusing the body moves the sequential focus starting point to the page's top.
    driver.execute_script("document.activeElement && document.activeElement.blur();"
                          "document.body.tabIndex = -1; document.body.focus();"
                          "document.body.removeAttribute('tabindex'); window.scrollTo(0, 0);")
    seen = []
    for _ in range(limit):
        ActionChains(driver).send_keys(Keys.TAB).perform()
        now = active_id(driver)
        seen.append(now)
        if now == element_id:
            ring = driver.execute_script(
                "var s = getComputedStyle(document.activeElement);"
                "return [s.outlineStyle, s.outlineWidth];")
            check(ring[0] != "none" and ring[1] not in ("0px", ""),
                  f"#{element_id} has no visible focus ring: {ring}")
            return seen
    raise AssertionError(f"#{element_id} not reached with Tab; went through {seen}")


def press(driver, element_id):
    tab_to(driver, element_id)
    ActionChains(driver).send_keys(Keys.ENTER).perform()


def type_into(driver, element_id, text):
    tab_to(driver, element_id)
    ActionChains(driver).send_keys(text).perform()


def shots(driver, outdir, name, screenshot):
    for width in (1280, 360):
        screenshot(driver, width, os.path.join(outdir, f"day-{name}-{width}.png"))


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


def day(driver, api, base, session, tokens, outdir, screenshot, seeded):
    """The page holds the control token and shows `session` running after its prompt."""
    # Pause at the run's end, then resume: each by Tab and Enter.
    wait(driver, 15, "the controls", lambda d: d.find_element(By.ID, "controls").is_displayed())
    press(driver, "pause-now")
    wait(driver, 30, "paused", lambda d: api.status(session)["state"] == "paused")
    wait(driver, 15, "Resume offered", lambda d: d.find_element(By.ID, "resume").is_displayed())
    tab_to(driver, "resume")
    shots(driver, outdir, "paused-focus-resume", screenshot)
    press(driver, "resume")
    wait(driver, 30, "running again", lambda d: api.status(session)["state"] in ("running",
                                                                               "finished"))
    print("paused now and resumed, by keyboard")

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
    print(f"results table: {len(rows)} items equal to results.json: "
          + ", ".join(f"{r[0]}={r[1]}" for r in rows))
    wait(driver, 15, "draft ready", lambda d: "draft" in d.find_element(By.ID, "cert-status").text)
    shots(driver, outdir, "finished-results", screenshot)

    # The draft PDF, downloaded through the page, is the API's bytes.
    downloads = os.path.join(outdir, "downloads")
    os.makedirs(downloads, exist_ok=True)
    for f in os.listdir(downloads):
        os.unlink(os.path.join(downloads, f))
    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": downloads})
    press(driver, "cert-pdf")
    want_name = f"draft-{session}.pdf"
    wait(driver, 30, "the PDF downloaded", lambda d: os.path.exists(
        os.path.join(downloads, want_name)))
    time.sleep(0.5)
    with open(os.path.join(downloads, want_name), "rb") as f:
        got = f.read()
    code, pdf = api.request("GET", f"/api/v1/sessions/{session}/certificate.pdf")
    check(code == 200 and got == pdf, f"the downloaded PDF ({len(got)} bytes) is not the API's "
                                      f"({len(pdf)} bytes)")
    print(f"draft PDF downloaded: {len(got)} bytes, equal to the API's")

    # A view token sees no control and no Issue.
    use_token(driver, tokens["view"])
    time.sleep(1)
    check(not driver.find_element(By.ID, "controls").is_displayed(), "a view token sees controls")
    check(not driver.find_element(By.ID, "issue-box").is_displayed(), "a view token sees Issue")
    shots(driver, outdir, "view-token", screenshot)

    # The signatory's token: the number shown before confirming is the one issued.
    use_token(driver, tokens["issue"])
    wait(driver, 15, "Issue offered", lambda d: d.find_element(By.ID, "issue").is_displayed())
    press(driver, "issue")
    wait(driver, 15, "the number shown", lambda d: d.find_element(By.ID, "issue-number").text)
    shown = driver.find_element(By.ID, "issue-number").text
    shots(driver, outdir, "issue-ask", screenshot)
    press(driver, "issue-yes")
    wait(driver, 30, "issued", lambda d: d.find_element(By.ID, "cert-status")
         .get_attribute("data-number") == shown)
    code, show = api.json("GET", f"/api/v1/sessions/{session}")
    issued = show["certificates"][-1]["number"]
    check(issued == shown, f"shown {shown} before confirming, issued {issued}")
    check(f"issued as {issued}" in driver.find_element(By.ID, "cert-status").text,
          "the page does not say issued as …")
    code, pdf = api.request("GET", f"/api/v1/sessions/{session}/certificate.pdf")
    check(code == 200 and pdf != got, "the frozen PDF is the draft's")
    shots(driver, outdir, "issued", screenshot)
    print(f"issued as {issued}, the number shown before confirming")

    # Issue again without an amendment: refused in plain words, in view on a phone.
    # On a phone: the page brings the refusal into view itself.
    phone(driver, True)
    try:
        driver.execute_script("document.getElementById('issue').hidden = false")  # an old page's
        press(driver, "issue")
        out = driver.find_element(By.ID, "issue-result")
        wait(driver, 15, "the refusal", lambda d: out.get_attribute("data-outcome") == "refused")
        time.sleep(0.3)
        seen, box = in_view(driver, "issue-result")
        check(seen, f"the refusal is not in view at 360 px: top, bottom, viewport {box}")
        driver.save_screenshot(os.path.join(outdir, "day-refused-360.png"))
    finally:
        phone(driver, False)
    print(f"second issue refused, in view at 360 px {box}: {out.text!r}")

    # The amendment: replaces the first, with its reason.
    driver.execute_script("document.getElementById('issue').hidden = true")
    press(driver, "amend-toggle")
    type_into(driver, "amend-reason", "customer address corrected")
    press(driver, "amend-go")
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
          (amended, issued, "amendment", "customer address corrected"), f"amendment: {last}")
    check(f"replaces {issued}" in driver.find_element(By.ID, "cert-status").text,
          "the page does not say what the amendment replaces")
    shots(driver, outdir, "amended", screenshot)
    print(f"amendment {amended} replaces {issued}")

    # Past sessions: one serial among the seeded 200, and the pages of all of them.
    type_into(driver, "f-serial", "PAST-137")
    ActionChains(driver).send_keys(Keys.ENTER).perform()
    wait(driver, 15, "one past session found", lambda d: d.find_element(
        By.ID, "past-count").get_attribute("data-total") == "1")
    items = driver.find_elements(By.CSS_SELECTOR, "#past button[data-session]")
    check([b.get_attribute("data-session") for b in items] == ["past-137"],
          f"found {[b.get_attribute('data-session') for b in items]}")
    press(driver, "past-search")  # the same search, by keyboard
    tab_to(driver, "f-serial")
    shots(driver, outdir, "past-found", screenshot)
    driver.execute_script("document.getElementById('f-serial').value = ''")
    press(driver, "past-search")
    total = seeded + 1  # and the session of this test
    wait(driver, 15, f"{total} past sessions", lambda d: d.find_element(
        By.ID, "past-count").get_attribute("data-total") == str(total))
    first = driver.find_element(By.CSS_SELECTOR, "#past button[data-session]") \
        .get_attribute("data-session")
    press(driver, "past-next")
    wait(driver, 15, "page 2", lambda d: d.find_element(By.ID, "past-page").text.startswith("2 /"))
    second = driver.find_element(By.CSS_SELECTOR, "#past button[data-session]") \
        .get_attribute("data-session")
    check(first == session and second == "past-180",
          f"newest first: page 1 starts {first}, page 2 {second}")
    # Opened read-only: the same view, without controls.
    driver.find_element(By.CSS_SELECTOR, "#past button[data-session]").click()
    wait(driver, 15, "the past session shown", lambda d: d.find_element(
        By.ID, "session-title").text == "past-180")
    check("read-only" in driver.find_element(By.ID, "readonly").text, "not marked read-only")
    print(f"past sessions: PAST-137 found among {total}; page 2 starts {second}, read-only")

    # The page in Chinese, by its switch.
    press(driver, "lang")
    wait(driver, 5, "zh", lambda d: d.execute_script("return document.documentElement.lang")
         == "zh-CN")
    check(driver.find_element(By.ID, "h-results").text == "校准结果（附录B）", "not in Chinese")
    shots(driver, outdir, "zh", screenshot)
    press(driver, "lang")
