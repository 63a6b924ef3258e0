"""The quick report (its plan at tiny sizes, tests/regression/tiny_report.py) in a real
headless browser (Debian's chromium + chromium-driver, driven by Selenium): the page loads,
every image resolves (naturalWidth > 0, which only the page's own JavaScript can tell), and
the console has no error (level SEVERE) or warning.

A control page with a missing image and a console error checks that the harness sees both.
Skips, saying why, where chromium, its driver or Selenium is missing (.ci/run installs them).
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from tiny_report import tiny_quick_report

CHROMIUM = next((p for p in map(shutil.which, ("chromium", "chromium-browser")) if p), None)
DRIVER = shutil.which("chromedriver")

if CHROMIUM is None or DRIVER is None:
    pytest.skip("headless browser test: chromium and chromedriver are not installed "
                "(apt-get install chromium chromium-driver)", allow_module_level=True)
webdriver = pytest.importorskip(
    "selenium.webdriver", reason="headless browser test: selenium is not installed "
    "(pip install -e '.[test]')")

# every <img>: its src, whether loading finished, its decoded size
IMAGES_JS = ("return Array.from(document.images).map("
             "i => [i.getAttribute('src'), i.complete, i.naturalWidth, i.naturalHeight]);")


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    os.environ.setdefault("SE_OFFLINE", "true")  # Selenium Manager: use the drivers given
    opts = Options()
    opts.binary_location = CHROMIUM
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
                "--window-size=1280,1024"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    drv = webdriver.Chrome(service=Service(DRIVER), options=opts)
    drv.set_page_load_timeout(60)
    try:
        yield drv
    finally:
        drv.quit()


def _open(drv: Any, page: Path) -> tuple[list[list[Any]], list[dict[str, Any]]]:
    """Load a page and wait for it; return its images and the console entries it logged."""
    drv.get_log("browser")  # drop what an earlier page left
    drv.get(page.resolve().as_uri())
    from selenium.webdriver.support.ui import WebDriverWait

    WebDriverWait(drv, 30).until(lambda d: d.execute_script(
        "return document.readyState === 'complete' && "
        "Array.from(document.images).every(i => i.complete);"))
    return drv.execute_script(IMAGES_JS), drv.get_log("browser")


def _problems(images: list[list[Any]], logs: list[dict[str, Any]]) -> list[str]:
    bad = [f"image {src!r} did not load (complete={done}, naturalWidth={w})"
           for src, done, w, _ in images if not done or not w]
    bad += [f"console {e['level']}: {e['message']}" for e in logs
            if e["level"] in ("SEVERE", "WARNING")]
    return bad


def test_harness_sees_a_broken_page(browser, tmp_path):
    page = tmp_path / "broken.html"
    page.write_text("<!doctype html><html><head><meta charset='utf-8'><title>x</title></head>"
                    "<body><img src='missing.png'><script>console.error('boom')</script>"
                    "</body></html>", encoding="utf-8")
    images, logs = _open(browser, page)
    problems = _problems(images, logs)
    assert any("missing.png" in p for p in problems), problems
    assert any("boom" in p for p in problems), problems


def test_report_in_browser(browser, tmp_path_factory):
    out, _ = tiny_quick_report(tmp_path_factory)
    page = out / "report.html"
    images, logs = _open(browser, page)
    assert browser.title == "hjump report"
    n_img = page.read_text(encoding="utf-8").count("<img ")
    # the quick report's charts: the SPH default case, Lopez y2(t) (its profiles from 5 s:
    # past the tiny run), the 1D profile, F1 sweep, Courant map, Stoker, G&C, two stability maps
    assert len(images) == n_img >= 10
    srcs = {src for src, *_ in images}
    assert {"sph_default.png", "lopez_y2.png"} <= srcs, srcs
    assert not _problems(images, logs), _problems(images, logs)
    for src, _, w, h in images:
        assert (out / src).exists()
        # a chart (the smallest is 6 x 4 in at 110 dpi), not a broken-image icon
        assert w >= 300 and h >= 200, (src, w, h)
    tables = browser.execute_script("return document.querySelectorAll('table').length;")
    assert tables == page.read_text(encoding="utf-8").count("<table>")
