"""End to end in a real browser: ``cogmap serve`` on a free loopback port, driven by
headless Chromium through Selenium (Debian's ``chromium`` and ``chromium-driver``; nothing is
downloaded). Type a room, pick the suggestion, see the route drawn and the steps listed;
switch the profile on the stairs building and see the answer change; follow "why".

Skipped when the browser or its driver is absent, except under CI (``CI=true``, set by
.ci/run, which installs them): there a missing browser fails the run."""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import subprocess
import sys
import threading
import time
import urllib.parse
import urllib.request

import pytest

from web_kb import stairs_kb

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")


def _need_browser():
    missing = [n for n, p in (("chromium", CHROMIUM), ("chromedriver", DRIVER)) if not p]
    try:
        import selenium  # noqa: F401
    except ImportError:
        missing.append("the selenium package")
    if missing:
        why = (f"no {' and no '.join(missing)}: install Debian's chromium and chromium-driver "
               "(apt-get install chromium chromium-driver) to run the browser tests")
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(why + " (CI must run them)")
        pytest.skip(why)


@contextlib.contextmanager
def _serving(kb):
    """``cogmap serve`` of knowledge base ``kb`` on a free port: its base URL."""
    proc = subprocess.Popen([sys.executable, "-m", "kbs", "serve", "--db", str(kb), "--port", "0"],
                            stderr=subprocess.PIPE, text=True)
    try:
        line = ""
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            line = proc.stderr.readline()
            m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
            if m:
                break
            if proc.poll() is not None:
                raise AssertionError(f"cogmap serve exited: {line}{proc.stderr.read()}")
        else:
            raise AssertionError("cogmap serve did not start within 60 s")
        # keep reading what the server says, so a full pipe never stalls it
        threading.Thread(target=proc.stderr.read, daemon=True).start()
        url = f"http://127.0.0.1:{m.group(1)}"
        urllib.request.urlopen(url + "/api/ping", timeout=10).read()
        yield url
    finally:
        proc.terminate()
        proc.wait(10)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    _need_browser()
    with _serving(stairs_kb(tmp_path_factory)) as url:
        yield url


@pytest.fixture(scope="module")
def browser():
    _need_browser()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1280,900"):
        opts.add_argument(a)
    drv = webdriver.Chrome(service=Service(DRIVER), options=opts)
    drv.set_page_load_timeout(60)
    yield drv
    drv.quit()


def _wait(drv, what, timeout=60):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(drv, timeout, poll_frequency=0.1).until(lambda d: what(d))


def _api(server, path):
    import json

    with urllib.request.urlopen(server + path, timeout=60) as r:
        return json.loads(r.read())


def _route_points(drv) -> int:
    return drv.execute_script(
        "const l = document.querySelector('#overlay polyline#route');"
        "return l ? l.points.numberOfItems : 0;")


def test_type_a_room_pick_the_suggestion_see_the_route_and_follow_why(server, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    drv = browser
    drv.get(server + "/buildings/tower")
    _wait(drv, lambda d: d.find_elements(By.CSS_SELECTOR, "#tabs button"))
    assert [b.text for b in drv.find_elements(By.CSS_SELECTOR, "#tabs button")] == ["F0", "F1"]
    box = drv.find_element(By.ID, "to")
    box.send_keys("11")
    option = _wait(drv, lambda d: [o for o in d.find_elements(By.CSS_SELECTOR,
                                                               "#to-list [role=option]")
                                   if o.get_attribute("data-ask") == "110 on F1"])
    option[0].click()   # the mouse: mousedown picks it
    _wait(drv, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#steps li")) > 0)
    expected = _api(server, "/api/route?to=110%20on%20F1")
    steps = [li.text.removesuffix(" why?") for li in drv.find_elements(By.CSS_SELECTOR, "#steps li")]
    assert steps == [s["text"] for s in expected["steps"]]
    # drawn: the route over the first level, numbered discs where steps start
    assert _route_points(drv) == len(expected["drawing"][0]["points_px"]) > 1
    shown = {g.get_attribute("data-step") for g in drv.find_elements(By.CSS_SELECTOR, "#overlay g.step")}
    assert shown == {str(s["n"]) for s in expected["drawing"][0]["steps"]} and "1" in shown
    # the other level holds the rest of it: its tab says so, and shows it
    f1 = drv.find_element(By.CSS_SELECTOR, "#tabs button[data-plan=tower_F1]")
    assert "has-route" in f1.get_attribute("class")
    f1.send_keys(Keys.ENTER)
    _wait(drv, lambda d: _route_points(d) == len(expected["drawing"][1]["points_px"]))
    assert "tower_F1" in drv.find_element(By.ID, "plan").get_attribute("src")
    # why: a link to the fact trace, readable
    drv.find_element(By.ID, "why-link").click()
    _wait(drv, lambda d: "Loading" not in d.find_element(By.ID, "why").text)
    why = _api(server, "/api/why?to=110%20on%20F1")
    assert drv.find_element(By.ID, "why").text.strip() == why["text"].strip()
    assert drv.find_element(By.ID, "what").text == "Why this route"


def test_keyboard_only_and_profile_switch_change_the_answer(server, browser):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select

    drv = browser
    drv.get(server + "/buildings/tower")
    _wait(drv, lambda d: d.find_elements(By.CSS_SELECTOR, "#profile option"))
    box = drv.find_element(By.ID, "to")
    box.send_keys("110 on F")
    _wait(drv, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#to-list [role=option]")) >= 2)
    first = drv.find_elements(By.CSS_SELECTOR, "#to-list [role=option]")[1].get_attribute("data-ask")
    box.send_keys(Keys.ARROW_DOWN, Keys.ARROW_DOWN, Keys.ENTER)
    assert box.get_attribute("value") == first == "110 on F1"
    _wait(drv, lambda d: _route_points(d) > 1)
    walker = [li.text for li in drv.find_elements(By.CSS_SELECTOR, "#steps li")]
    assert any("stairs" in s for s in walker)
    Select(drv.find_element(By.ID, "profile")).select_by_value("wheelchair")
    msg = _wait(drv, lambda d: d.find_element(By.ID, "message").is_displayed()
                and d.find_element(By.ID, "message"))
    assert "no walkable route" in msg.text and "no stairs on wheels" in msg.text
    assert _route_points(drv) == 0 and not drv.find_elements(By.CSS_SELECTOR, "#steps li")
    # a ground-floor room needs no stairs: the wheelchair is routed there
    box.clear()
    box.send_keys("104 on F0", Keys.ENTER)
    _wait(drv, lambda d: _route_points(d) > 1)
    assert not drv.find_element(By.ID, "message").is_displayed()
    assert "profile=wheelchair" in drv.current_url


def test_did_you_mean_and_a_phone_sized_screen(server, browser):
    from selenium.webdriver.common.by import By

    drv = browser
    drv.set_window_size(390, 844)
    try:
        drv.get(server + "/buildings/tower")
        _wait(drv, lambda d: d.find_elements(By.CSS_SELECTOR, "#tabs button"))
        drv.find_element(By.ID, "to").send_keys("corridr")
        hint = _wait(drv, lambda d: d.find_elements(By.CSS_SELECTOR, "#to-list .hint"))
        assert "Did you mean" in hint[0].text
        options = drv.find_elements(By.CSS_SELECTOR, "#to-list [role=option]")
        assert options and options[0].text.startswith("corridor A")
        # nothing wider than the screen; the plan fits its width
        wide = drv.execute_script("return document.documentElement.scrollWidth")
        inner = drv.execute_script("return window.innerWidth")
        assert wide <= inner
        img = drv.find_element(By.ID, "plan")
        assert 0 < img.size["width"] <= inner
    finally:
        drv.set_window_size(1280, 900)


@pytest.fixture(scope="module")
def said_server(tmp_path_factory):
    """The Open-RMF level of tests/test_why_not_drawn.py: its middle door is declared in
    the YAML and drawn as wall."""
    from test_rmf_drawn_doors import _building

    _need_browser()
    folder = tmp_path_factory.mktemp("said_web")
    kb = folder / "kb.db"
    subprocess.run([sys.executable, "-m", "kbs", "build", str(_building(folder, geometry=True)),
                    "--db", f"sqlite:///{kb}"], check=True, capture_output=True)
    with _serving(kb) as url:
        yield url


def test_the_route_panel_shows_the_answers_notes(said_server, browser):
    """A route to the room behind the door the drawing leaves out: the panel lists the
    note the text answer prints (docs/json.md `notes`) under the steps; a route through
    drawn doors shows none."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    drv = browser
    name = _api(said_server, "/api/buildings")[0]["name"]
    drv.get(said_server + "/buildings/" + urllib.parse.quote(name))
    _wait(drv, lambda d: d.find_elements(By.CSS_SELECTOR, "#tabs button"))

    def ask(origin, target):
        for box, text in (("from", origin), ("to", target)):
            drv.find_element(By.ID, box).clear()
            drv.find_element(By.ID, box).send_keys(text)
        drv.find_element(By.ID, "to").send_keys(Keys.ENTER)
        q = urllib.parse.urlencode({"from": origin, "to": target})
        expected = _api(said_server, "/api/route?" + q)
        _wait(drv, lambda d: [li.text.removesuffix(" why?") for li in
                              d.find_elements(By.CSS_SELECTOR, "#steps li")]
              == [s["text"] for s in expected["steps"]])
        shown = [li.text for li in drv.find_elements(By.CSS_SELECTOR, "#notes li")]
        return expected, shown, drv.find_element(By.ID, "notes").is_displayed()

    expected, shown, visible = ask("corridor_place", "mid_place")
    assert len(expected["notes"]) == 1 and "mid_door" in expected["notes"][0]["text"]
    assert shown == [n["text"] for n in expected["notes"]] and visible
    expected, shown, visible = ask("corridor_place", "west_place")
    assert expected["notes"] == [] and shown == [] and not visible
