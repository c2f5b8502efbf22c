"""The records page in headless Chromium, for records.page and records.stations (docs/records.md
"The page"): `gyrocal-archive serve` started on 127.0.0.1:0 with a records token, a browser that
saves downloads into a folder of the test's, and the page's certificate downloads driven as a
user drives them (a button pressed, or reached with Tab and pressed with Enter).

Needs selenium (/usr/bin/python3's dist-packages), chromium and chromium-driver; without them
the test exits 77 (a skip, with the reason) when it imports this module.
"""

import hashlib
import os
import re
import shutil
import subprocess
import sys
import time

SKIP = 77
CHROMEDRIVER = "/usr/bin/chromedriver"

try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait  # noqa: F401  (the tests')
except ImportError as e:
    print(f"SKIP: selenium is not installed ({e}); apt-get install python3-selenium")
    sys.exit(SKIP)


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def browser(downloads):
    """Headless Chromium saving every download into `downloads`, without asking."""
    if not os.access(CHROMEDRIVER, os.X_OK) or not shutil.which("chromium"):
        print("SKIP: chromium or chromium-driver is not installed")
        sys.exit(SKIP)
    opts = webdriver.ChromeOptions()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1280,900"):
        opts.add_argument(a)
    opts.add_experimental_option("prefs", {"download.default_directory": downloads,
                                           "download.prompt_for_download": False})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(20)
    # Headless Chromium saves downloads only where it is told to.
    driver.execute_cdp_cmd("Browser.setDownloadBehavior",
                           {"behavior": "allow", "downloadPath": downloads})
    return driver


def saved(downloads, name, timeout=15):
    """The bytes of the file `name` once Chromium has finished saving it."""
    path = os.path.join(downloads, name)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if os.path.exists(path) and not os.path.exists(path + ".crdownload"):
            with open(path, "rb") as f:
                return f.read()
        time.sleep(0.05)
    raise AssertionError(f"no download {name}; the folder holds {sorted(os.listdir(downloads))}")


def sha256(data):
    return hashlib.sha256(data).hexdigest()


def token(archive, tokens, name="quality manager"):
    """A records token made by `gyrocal-archive token create`, printed once."""
    r = subprocess.run([archive, "token", "create", "--name", name, "--tokens", tokens],
                       capture_output=True, text=True, timeout=30)
    check(r.returncode == 0, f"token create: {r.stdout}{r.stderr}")
    made = r.stdout.strip()
    check(re.fullmatch(r"gct_[0-9a-f]{8}_[A-Za-z0-9_-]{43}", made), f"token {made!r}")
    return made


def serve(archive, tokens, database):
    """`gyrocal-archive serve` on a port the kernel picks: (process, base URL)."""
    server = subprocess.Popen([archive, "serve", "--listen", "127.0.0.1:0", "--tokens", tokens,
                               "--database", database],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = server.stdout.readline()
    m = re.search(r"records page on (http://127\.0\.0\.1:\d+)/", line)
    if not m:
        server.kill()
        raise AssertionError(f"serve said {line!r}; {server.stderr.read()}")
    return server, m.group(1)


def stop(server):
    server.terminate()
    try:
        server.wait(timeout=10)
    except subprocess.TimeoutExpired:
        server.kill()


def tab_to(driver, start_id, label, limit=200):
    """Presses Tab from the element `start_id` until the focus is on the control whose
    accessible name (aria-label) is `label`; returns how many presses it took."""
    driver.execute_script("document.getElementById(arguments[0]).focus();", start_id)
    for tabs in range(1, limit):
        driver.switch_to.active_element.send_keys(Keys.TAB)
        if driver.switch_to.active_element.get_attribute("aria-label") == label:
            return tabs
    raise AssertionError(f"Tab never reached the control '{label}'")


def press(driver, station, number, kind):
    """Clicks the `kind` ("pdf" or "dcc") button of the row of certificate `number` of
    `station` (its first and sixth cells)."""
    row = driver.find_element(By.XPATH, f"//table[@id='certificates']//tr[td[1]='{number}' "
                                        f"and td[6]='{station}']")
    row.find_element(By.CSS_SELECTOR, "button." + kind).click()


def label(kind, number, version, replaced_by=""):
    """The accessible name the page gives a version's download button (records.html)."""
    visible = kind.upper() + (" (replaced)" if replaced_by else "")
    what = f"{number} version {version}" + (f", replaced by {replaced_by}" if replaced_by else "")
    return f"{visible}: download the issued {kind.upper()} of {what}"


def file_name(station, number, version, replaced_by, kind):
    """The name the page saves a version's file under (records.html download())."""
    stem = (f"{number}_v{version}" + (f"_replaced-by-{replaced_by}" if replaced_by else "") +
            f"_{station}")
    return re.sub(r"[^A-Za-z0-9._-]", "_", stem) + (".xml" if kind == "dcc" else ".pdf")
