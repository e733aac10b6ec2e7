"""The screenshots of docs/img/web_*.png: ``cogmap serve`` in headless Chromium.

    .venv/bin/python tests/web_screenshots.py KB.db docs/img

KB.db: the two-level stairs building of tests/web_kb.py (or any knowledge base holding a
room "110 on F1"). Not a test; run by hand when the page changes."""

from __future__ import annotations

import re
import subprocess
import sys
import time
from pathlib import Path


def main(db: str, out: str) -> int:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    proc = subprocess.Popen([sys.executable, "-m", "kbs", "serve", "--db", db, "--port", "0"],
                            stderr=subprocess.PIPE, text=True)
    try:
        port = None
        while port is None:
            m = re.search(r":(\d+)/", proc.stderr.readline())
            port = m and m.group(1)
        url = f"http://127.0.0.1:{port}"
        opts = webdriver.ChromeOptions()
        opts.binary_location = "/usr/bin/chromium"
        for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"):
            opts.add_argument(a)
        drv = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
        wait = WebDriverWait(drv, 60)
        try:
            shots = [("web_route.png", (1280, 1000), "/buildings/tower?to=110+on+F1", "#steps li"),
                     ("web_phone.png", (390, 1400), "/buildings/tower?to=104+on+F0", "#steps li"),
                     ("web_wheelchair.png", (1280, 700),
                      "/buildings/tower?to=110+on+F1&profile=wheelchair", "#message:not([hidden])"),
                     ("web_why.png", (1000, 900), "/why?to=110+on+F1", "#steps li")]
            for name, (w, h), path, ready in shots:
                drv.set_window_size(w, h)
                drv.get(url + path)
                wait.until(lambda d: d.find_elements(By.CSS_SELECTOR, ready))
                time.sleep(0.5)  # the plan picture
                drv.save_screenshot(str(Path(out) / name))
                print(f"wrote {Path(out) / name}")
            drv.set_window_size(1280, 1000)
            drv.get(url + "/buildings/tower")
            wait.until(lambda d: d.find_elements(By.CSS_SELECTOR, "#tabs button"))
            drv.find_element(By.ID, "to").send_keys("11")
            wait.until(lambda d: d.find_elements(By.CSS_SELECTOR, "#to-list [role=option]"))
            drv.save_screenshot(str(Path(out) / "web_suggest.png"))
            print(f"wrote {Path(out) / 'web_suggest.png'}")
        finally:
            drv.quit()
    finally:
        proc.terminate()
        proc.wait(10)
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
