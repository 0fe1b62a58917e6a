"""The page (GET /) in a real headless Chromium, driven by Selenium through chromedriver.

Run by `.ci/browser-test`, which installs Chromium and Selenium and starts `repose serve` on
a fresh SQLite file; this script gets the server's address and a folder for screenshots:

    python page.py http://127.0.0.1:PORT OUT_DIR

It checks, with JavaScript on: the empty index renders; a material file registered through
the form is listed; a sweep queued through the form is in the API's queue and its page
updates itself to `succeeded` without a reload; the angle figure loads and the runs table
has a row per run with its deposit figure; a bad form field is refused naming the field; the
cancel button cancels a running job. With JavaScript off: the index lists the jobs and the
job form still queues one. Exit 0 when every check holds; screenshots in OUT_DIR.
"""

import json
import os
import sys
import time
import urllib.request

from selenium import webdriver
from selenium.common.exceptions import StaleElementReferenceException, WebDriverException
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

BASE, OUT = sys.argv[1], sys.argv[2]
MATERIAL = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "materials", "m2.json")
# The heaping scene of tests/figures.rs: 8% of M2's fill, softened; a few seconds a run.
HEAP = {"fill_mass_fraction": 0.08, "stiffness_scale": 3e-4, "lift_speed_m_s": 0.2,
        "rest_speed_m_s": 0.1}


def browser(javascript):
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1300,1600"]:
        options.add_argument(flag)
    if not javascript:
        options.add_experimental_option(
            "prefs", {"profile.managed_default_content_settings.javascript": 2})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def api(path):
    with urllib.request.urlopen(BASE + path) as r:
        return json.load(r)


def check(condition, what):
    if not condition:
        raise AssertionError(what)
    print("ok:", what)


def watch(driver, seconds):
    """A wait that polls through the page's own refreshes: the script replaces `main`, so an
    element found a moment ago may be gone when it is read."""
    return WebDriverWait(driver, seconds, poll_frequency=0.5,
                         ignored_exceptions=[StaleElementReferenceException])


def submit(driver, button):
    """Clicks a form's button and waits until the browser has left the page."""
    page = driver.find_element(By.TAG_NAME, "html")
    driver.find_element(By.CSS_SELECTOR, button).click()

    def left(_):
        try:
            page.is_enabled()
            return False
        except (StaleElementReferenceException, WebDriverException):
            # Chromium may also say "node does not belong to the document": gone all the same.
            return True

    WebDriverWait(driver, 60).until(left)


def queue(driver, kind, friction, fidelity):
    driver.get(BASE + "/")
    Select(driver.find_element(By.NAME, "kind")).select_by_value(kind)
    driver.find_element(By.NAME, "friction_deg").send_keys(friction)
    driver.find_element(By.NAME, "replicates").send_keys("1")
    driver.find_element(By.NAME, "fidelity").send_keys(json.dumps(fidelity))
    submit(driver, "#job-form button")


def status(driver):
    return driver.find_element(By.CSS_SELECTOR, "#job td.status").text


def main():
    os.makedirs(OUT, exist_ok=True)
    driver = browser(javascript=True)
    try:
        driver.get(BASE + "/")
        check(driver.title == "repose", "the index loads")
        check(driver.find_element(By.TAG_NAME, "html").get_attribute("data-js") == "on",
              "JavaScript is on (the page's script ran)")
        check(driver.find_element(By.ID, "no-jobs").is_displayed(), "no jobs at first")
        driver.save_screenshot(os.path.join(OUT, "index-empty.png"))

        driver.find_element(By.NAME, "material").send_keys(os.path.abspath(MATERIAL))
        submit(driver, "#material-form button")
        notice = driver.find_element(By.ID, "notice").text
        check("Registered material M2" in notice, f"the material is registered: {notice!r}")
        rows = driver.find_elements(By.CSS_SELECTOR, "#materials tr.material")
        check(len(rows) == 1, "the material is listed")

        queue(driver, "sweep", "20,40", HEAP)
        job_id = driver.current_url.rsplit("/", 1)[-1]
        check(driver.current_url.endswith("/jobs/" + job_id) and job_id.startswith("j-"),
              f"the form leads to the job's page ({driver.current_url})")
        queued = api(f"/v1/jobs/{job_id}")
        check(queued["kind"] == "sweep" and queued["progress"]["runs_total"] == 2,
              f"the API has the queued job: {queued['status']}, 2 runs")
        watch(driver, 120).until(lambda d: status(d) == "succeeded")
        check(True, "the job's page turned to succeeded by itself (no reload)")
        watch(driver, 20).until(lambda d: d.execute_script(
            "var i = document.getElementById('angles');"
            "return i !== null && i.complete && i.naturalWidth > 0;"))
        check(True, "the angle figure is drawn")
        runs = driver.find_elements(By.CSS_SELECTOR, "#runs tr.run")
        check(len(runs) == 2, f"a row per run ({len(runs)})")
        links = [a.get_attribute("href") for a in
                 driver.find_elements(By.CSS_SELECTOR, "#runs a")]
        check(len(links) == 2 and all(l.endswith("/deposit.svg") for l in links),
              "each run links its deposit figure")
        check(driver.find_element(By.LINK_TEXT, "runs.csv").is_displayed(), "CSV links")
        driver.save_screenshot(os.path.join(OUT, "job.png"))
        driver.get(links[0])
        texts = driver.find_elements(By.TAG_NAME, "text")
        check(sum(t.text.startswith("direction ") for t in texts) == 8,
              "the deposit figure has its 8 directions")
        driver.save_screenshot(os.path.join(OUT, "deposit.png"))

        queue(driver, "sweep", "20,abc", HEAP)
        refusal = driver.find_element(By.ID, "refusal").text
        check(refusal.startswith("friction_deg"), f"a bad field is named: {refusal!r}")

        queue(driver, "sweep", "30", {})
        long_job = driver.current_url.rsplit("/", 1)[-1]
        submit(driver, "#cancel-form button")
        # The page refreshes itself while the job is active, until it shows the cancellation.
        watch(driver, 60).until(lambda d: status(d) == "cancelled")
        check(api(f"/v1/jobs/{long_job}")["status"] == "cancelled",
              "the cancel button cancels the job")
    finally:
        driver.quit()

    driver = browser(javascript=False)
    try:
        driver.get(BASE + "/")
        check(driver.find_element(By.TAG_NAME, "html").get_attribute("data-js") is None,
              "JavaScript is off (the page's script did not run)")
        jobs = driver.find_elements(By.CSS_SELECTOR, "#jobs tr.job")
        check(len(jobs) == 2, f"with JavaScript off the index lists the jobs ({len(jobs)})")
        queue(driver, "sweep", "30", HEAP)
        job_id = driver.current_url.rsplit("/", 1)[-1]
        check(api(f"/v1/jobs/{job_id}")["progress"]["runs_total"] == 1,
              "with JavaScript off the form queues a job")
        deadline = time.time() + 120
        while status(driver) != "succeeded" and time.time() < deadline:
            time.sleep(1)
            driver.refresh()
        check(status(driver) == "succeeded", "a reload shows it finished")
        driver.save_screenshot(os.path.join(OUT, "job-no-javascript.png"))
    finally:
        driver.quit()
    print("browser test: all checks passed")


if __name__ == "__main__":
    main()
