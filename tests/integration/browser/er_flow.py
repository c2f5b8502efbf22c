"""The points on the page (issue 25 item 1: "the 12 point deviations Eᵢ with their Rᵢ") and a
real abort, on a second gyrocald in virtual time (sim_speed 0): the spec's own
procedures/clause7/repeatability.yaml (SPEC 7.5: 7.4 ten times, 12 points) runs to its end in a
few seconds, then the page's points table is checked row by row against results.json's
`points` and against Eᵢ and Rᵢ worked out here from raw.csv; then a session waiting at its first
prompt is aborted from the page, by keyboard, through the confirmation that names it.
Contrast (WCAG AA) is measured on the page with all of that shown, in both languages."""

import csv
import io
import os
import statistics
import time

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import WebDriverWait

import a11y
from a11y import check, press, tab_to

# A session that waits for the operator before it takes anything: stays live at no station
# time, so the abort has something to abort.
PROMPT_FIRST = """\
procedure: prompt-first
spec_clause: "7.4"
title: Dashboard test - a prompt before any reading
requires: { axis: up }
steps:
  - prompt: "Mount the instrument, then confirm"
  - run:
      - move_to: { angle: 30 deg, rate: 60 deg/s }
      - sample: { item: E, point: 30 deg, average: 1 s }
analysis:
  items: [E]
"""


def wait(driver, seconds, what, predicate):
    try:
        return WebDriverWait(driver, seconds, poll_frequency=0.1).until(lambda d: predicate(d))
    except Exception as e:
        raise AssertionError(f"timed out after {seconds} s waiting for {what}") from e


def expected_points(raw_csv):
    """Eᵢ and Rᵢ from the readings alone (SPEC 7.4, 7.5): Eᵢ,ⱼ = (Mᵢ − Sᵢ) × 3600″ of repeat j at
    point i; E's points are the first repeat's (Decision "Which readings feed which item"),
    Rᵢ the Bessel standard deviation of Eᵢ,₁ … Eᵢ,₁₀. {point_deg: (E_arcsec, R_arcsec)}."""
    rows = csv.DictReader(io.StringIO("\n".join(
        line for line in raw_csv.splitlines() if line and not line.startswith("#"))))
    by_point = {}
    for r in rows:
        if r["item"] != "E":
            continue
        e = (float(r["gyro_deg"]) - float(r["table_deg"])) * 3600.0
        by_point.setdefault(float(r["point_deg"]), {})[int(r["repeat"])] = e
    return {p: (reps[1], statistics.stdev(reps[j] for j in sorted(reps)))
            for p, reps in by_point.items()}


def page_rows(driver, table):
    return driver.execute_script(
        "return Array.from(document.querySelectorAll('#" + table + " tbody tr')).map("
        "function (r) { return [r.dataset.item].concat(Array.from(r.cells).map("
        "function (c) { return c.textContent; })); })")


def check_supplementary(driver, d, api, press_session):
    """Issue 27 item 4: the Allan noise terms on the console, declared outside the
    specification: procedures/supplementary/allan.yaml (1 h warm-up, 2 h record at 100 Hz, in
    virtual time) on the sim's default gyro; the page's supplementary table holds exactly
    results.json's supplementary items (a term the record does not resolve shown "not
    resolved", not hidden), under a heading that says they are outside the specification, and
    none of them is in the Appendix B table."""
    session = d.start_session("supplementary/allan")
    d.wait_for(session, lambda s: s["state"] == "finished", "the static record finished", 90)
    code, body = api.json("GET", f"/api/v1/sessions/{session}/results")
    check(code == 200 and body["ok"], f"results: {code} {body}")
    supp = [i for i in body["results"]["items"] if i["supplementary"]]
    want = [i for i in supp if i["value"] is not None or i["resolved"] is False]
    check(len(supp) == 5 and len(want) == 5,
          f"the five Allan terms: {[(i['id'], i.get('supplementary')) for i in body['results']['items']]}")
    press_session(session)
    wait(driver, 15, "the supplementary table", lambda dr: len(page_rows(dr, "supp-table")) == 5)
    rows = page_rows(driver, "supp-table")
    for item, row in zip(want, rows):
        check(row[0] == item["id"] and row[4] == item["statement_en"],
              f"row {row} for {item['id']}: results.json says {item['statement_en']!r}")
    heading = driver.find_element(By.ID, "h-supp").text
    check("outside the specification" in heading, f"supplementary heading {heading!r}")
    main = [r[0] for r in page_rows(driver, "results-table")]
    check(not [i for i in main if i.startswith("ADEV.")], f"Allan terms in Appendix B: {main}")
    print(f"supplementary: {[(r[0], r[4]) for r in rows]} under {heading!r}")
    return session


def page_points(driver):
    return driver.execute_script(
        "return Array.from(document.querySelectorAll('#points-table tbody tr')).map("
        "function (r) { return Array.from(r.cells).map(function (c) { return c.textContent; }); })")


def run(build, source, Daemon, Api, browser_driver, outdir, screenshot):
    """Its own daemon (virtual time), the shared browser; returns the seconds it took."""
    t0 = time.time()
    lab = os.path.join(os.path.abspath(source), "config", "laboratory.yaml")
    d = Daemon(build, source, speed=0.0, extra_procedures={"test/prompt-first.yaml": PROMPT_FIRST},
               extra_config=f"http: {{listen: '127.0.0.1:0'}}\nlaboratory: {lab}\n")
    # The Allan deviation of a static record needs the station's nominal K (the sim's
    # k_nominal, 2768 counts/°): without gyro.counts_per_deg its start is refused.
    station = os.path.join(d.stations, "sim.yaml")
    with open(station) as f:
        text = f.read()
    check("\ngyro:\n" in text, "config/sim.yaml has no top-level gyro: block")
    with open(station, "w") as f:
        f.write(text.replace("\ngyro:\n", "\ngyro:\n  counts_per_deg: 2768\n", 1))
    driver = browser_driver
    try:
        d.start()
        base = f"http://127.0.0.1:{d.http_port()}"
        view = d.create_token("viewer", "view")
        control = d.create_token("alice", "control")
        api = Api(base, view)
        session = d.start_session("clause7/repeatability")
        d.wait_for(session, lambda s: s["state"] == "finished", "repeatability finished", 60)

        code, body = api.json("GET", f"/api/v1/sessions/{session}/results")
        check(code == 200 and body["ok"], f"results: {code} {body}")
        want = body["results"]["points"]
        code, raw = api.request("GET", f"/api/v1/sessions/{session}/raw.csv")
        check(code == 200, f"raw.csv: {code}")
        mine = expected_points(raw.decode())
        check(len(want) == 12 and len(mine) == 12, f"{len(want)} points in results.json, "
                                                    f"{len(mine)} in raw.csv; 7.4 has 12")

        driver.get(f"{base}/#token={control}")
        wait(driver, 15, "the event stream", lambda dr: dr.find_element(By.ID, "conn")
             .get_attribute("data-state") == "live")
        # No live session: choose the finished one in the list, by keyboard.
        target = f'#sessions button[data-session="{session}"]'
        wait(driver, 15, "the session listed", lambda dr: dr.find_elements(By.CSS_SELECTOR, target))
        press(driver, target)
        wait(driver, 15, "the 12 points on the page", lambda dr: len(page_points(dr)) == 12)
        rows = page_points(driver)
        for p, row in zip(want, rows):
            check(float(row[0]) == p["point_deg"], f"row {row} for point {p['point_deg']}")
            check(float(row[1]) == p["E_arcsec"] and float(row[2]) == p["R_arcsec"],
                  f"{p['point_deg']}°: shown E {row[1]}, R {row[2]}; results.json {p}")
            e, r = mine[p["point_deg"]]
            # Equal to the readings' own figures to far below the display's 0.01″.
            check(abs(float(row[1]) - e) < 1e-6 and abs(float(row[2]) - r) < 1e-6,
                  f"{p['point_deg']}°: shown E {row[1]}, R {row[2]}; from raw.csv {e}, {r}")
        worst = max(mine.values(), key=lambda er: er[1])[1]
        shown_r = driver.execute_script(
            "var r = document.querySelector('#results-table tr[data-item=\"R\"] .v');"
            "return r ? Number(r.dataset.value) : null")
        check(shown_r is not None and abs(shown_r - worst) < 1e-6,
              f"R shown {shown_r}, max Rᵢ from raw.csv {worst} (7.5: R = max Rᵢ)")
        print("points table: 12 rows equal to results.json and to raw.csv's Eᵢ, Rᵢ; "
              f"R = max Rᵢ = {worst:.4f}″")
        os.makedirs(outdir, exist_ok=True)
        screenshot(driver, 1280, os.path.join(outdir, "er-points-1280.png"))

        def press_session(sid):
            sel = f'#sessions button[data-session="{sid}"]'
            wait(driver, 20, f"{sid} listed", lambda dr: dr.find_elements(By.CSS_SELECTOR, sel))
            press(driver, sel)

        allan = check_supplementary(driver, d, api, press_session)
        screenshot(driver, 1280, os.path.join(outdir, "allan-supplementary-1280.png"))
        a11y.check_contrast(driver, "Allan supplementary results, en")
        press_session(session)
        wait(driver, 15, "the 12 points again", lambda dr: len(page_points(dr)) == 12)
        check(allan != session, "one session twice")
        screenshot(driver, 360, os.path.join(outdir, "er-points-360.png"))
        a11y.check_contrast(driver, "E and R results, en")
        press(driver, "lang", "space")
        wait(driver, 5, "zh", lambda dr: dr.execute_script(
            "return document.documentElement.lang") == "zh-CN")
        a11y.check_contrast(driver, "E and R results, zh")
        press(driver, "lang")
        wait(driver, 5, "en", lambda dr: dr.execute_script(
            "return document.documentElement.lang") == "en")

        # Abort, asked again with the session's name, by keyboard (issue 25 item 3).
        waiting = d.start_session("test/prompt-first")
        d.wait_for(waiting, lambda s: s["state"] == "waiting", "the prompt", 30)
        target = f'#sessions button[data-session="{waiting}"]'
        wait(driver, 20, "the waiting session listed",
             lambda dr: dr.find_elements(By.CSS_SELECTOR, target))
        press(driver, target, "space")
        wait(driver, 15, "the controls", lambda dr: dr.find_element(By.ID, "controls")
             .is_displayed() and dr.find_element(By.ID, "session-title").text == waiting)
        press(driver, "abort")
        wait(driver, 5, "the abort question", lambda dr: dr.find_element(By.ID, "abort-ask")
             .is_displayed())
        asked = driver.find_element(By.ID, "abort-text").text
        check(waiting in asked, f"the abort question does not name {waiting}: {asked!r}")
        check(a11y.active_id(driver) == "abort-no", "the question's focus is not on Keep")
        ActionChains(driver).send_keys(Keys.ENTER).perform()  # Keep it running
        wait(driver, 5, "the question gone", lambda dr: not dr.find_element(
             By.ID, "abort-ask").is_displayed())
        check(api.status(waiting)["state"] == "waiting", "Keep it running aborted it")
        press(driver, "abort", "space")
        wait(driver, 5, "the abort question again", lambda dr: dr.find_element(
             By.ID, "abort-ask").is_displayed())
        tab_to(driver, "abort-yes")
        screenshot(driver, 1280, os.path.join(outdir, "abort-ask-focus-1280.png"))
        press(driver, "abort-yes")
        wait(driver, 15, "aborted", lambda dr: api.status(waiting)["state"] == "aborted")
        wait(driver, 15, "the page says aborted", lambda dr: dr.find_element(
             By.ID, "state").text.lower() == "aborted")
        print(f"abort asked naming {waiting} ({asked!r}), kept once, then aborted, by keyboard")
    finally:
        d.close()
    return time.time() - t0

