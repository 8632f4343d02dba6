"""Open the HTML report in headless Chromium: visible, offline, inert, phone-sized."""

from __future__ import annotations

import base64
import json
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest

from audit.cache import Cache
from audit.figures import FigureInput, FigureResult, RenderedFigure, render
from audit.report import write_report
from audit.results import load_results

pytestmark = pytest.mark.browser

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
DATA = Path(__file__).parent / "data"

# In CI the browser and its driver are installed by .ci/run, so a missing one must fail the
# run there rather than quietly skip the only test that proves the page works in a browser.
_MISSING = [p.name for p in (CHROMIUM, CHROMEDRIVER) if not p.exists()]
if _MISSING and not os.environ.get("CI"):
    pytest.skip(f"{' and '.join(_MISSING)} not installed (apt-get install chromium "
                "chromium-driver)", allow_module_level=True)

if not os.environ.get("CI"):
    pytest.importorskip("selenium")
from selenium import webdriver  # noqa: E402  (after the skip: CI must import it or fail)
from selenium.common.exceptions import NoAlertPresentException  # noqa: E402
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("browser-report")
    results = load_results(DATA / "report_fixture_results.json")
    drawn = json.loads((DATA / "report_fixture_figures.json").read_text(encoding="utf-8"))
    # The fixture's stand-in SVGs replaced by a figure the stage draws (report-wide, as
    # real figures are), so the page is tested with what it really shows.
    real = render(FigureInput("x", "bars", {}, (), FigureResult(
        "value", None, "score", "%", None, None, None, None,
        ({"label": "map 1", "value": 1.0}, {"label": "map 2", "value": 2.0}), {})),
        label="bars")
    figures = {cid: tuple(RenderedFigure(**{**f, "svg": real if f["svg"] else None})
                          for f in figs) for cid, figs in drawn.items()}
    write_report(results, pd.read_csv(DATA / "report_fixture_runs.csv"), out, figures=figures)
    return out / "index.html"


@pytest.fixture(scope="module")
def claims() -> list[dict]:
    return json.loads((DATA / "report_fixture_results.json").read_text(encoding="utf-8"))["claims"]


@pytest.fixture()
def browser(tmp_path: Path) -> Iterator[webdriver.Chrome]:
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
                "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
                f"--user-data-dir={tmp_path / 'profile'}", "--window-size=1280,900"):
        options.add_argument(arg)
    # The performance log records every request the page makes (Network.* events).
    options.set_capability("goog:loggingPrefs", {"performance": "ALL"})
    service = Service(str(CHROMEDRIVER)) if CHROMEDRIVER.exists() else Service()
    driver = webdriver.Chrome(options=options, service=service)
    try:
        yield driver
    finally:
        driver.quit()


def _emulate(driver: webdriver.Chrome, width: int, height: int = 900) -> None:
    """Set the viewport exactly; headless windows have a minimum width above phone size."""
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
        "width": width, "height": height, "deviceScaleFactor": 1, "mobile": width < 600})


def _screenshot(driver: webdriver.Chrome, path: Path, width: int, max_height: int = 6000) -> Path:
    """Save a screenshot of the top of the full page (beyond the viewport) as PNG."""
    height = min(driver.execute_script("return document.documentElement.scrollHeight"),
                 max_height)
    shot = driver.execute_cdp_cmd("Page.captureScreenshot", {
        "format": "png", "captureBeyondViewport": True,
        "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": 1}})
    path.write_bytes(base64.b64decode(shot["data"]))
    # Keep a copy outside pytest's tmp dir when asked (e.g. to attach to a CI run).
    if os.environ.get("REPORT_SCREENSHOT_DIR"):
        keep = Path(os.environ["REPORT_SCREENSHOT_DIR"])
        keep.mkdir(parents=True, exist_ok=True)
        shutil.copy(path, keep / path.name)
    return path


# Chromium's own pages (the new-tab page it starts on) log requests too; they are not the
# report's and are told apart by the document that made them.
_BROWSER_INTERNAL = ("chrome://", "chrome-untrusted://", "chrome-search://", "devtools://")


def _requested_urls(driver: webdriver.Chrome) -> list[str]:
    """Return the URL of every request logged since the last call, except Chromium's own."""
    urls = []
    for entry in driver.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message.get("method") == "Network.requestWillBeSent":
            params = message["params"]
            if not str(params.get("documentURL", "")).startswith(_BROWSER_INTERNAL):
                urls.append(params["request"]["url"])
    return urls


def test_desktop_page_is_visible_offline_and_inert(browser: webdriver.Chrome, report: Path,
                                                   claims: list[dict], tmp_path: Path) -> None:
    _emulate(browser, 1280)
    url = report.as_uri()
    _requested_urls(browser)  # drain what the browser logged before it opened the report
    browser.get(url)
    shot = _screenshot(browser, tmp_path / "report-desktop.png", 1280)
    assert shot.stat().st_size > 10_000
    print(f"desktop screenshot: {shot}")

    # The summary and every claim row are on screen for a reader, not just in the DOM.
    assert browser.find_element(By.ID, "summary").is_displayed()
    cards = browser.find_elements(By.CSS_SELECTOR, "#summary .stat")
    assert cards and all(c.is_displayed() for c in cards)
    rows = browser.find_elements(By.CSS_SELECTOR, "table.claims tr.claim-row")
    assert len(rows) == len(claims)
    for row, claim in zip(rows, claims, strict=True):
        assert row.is_displayed()
        assert claim["id"] in row.text

    # No network: nothing but the page itself was fetched, and no resource at all loaded.
    resources = browser.execute_script(
        "return performance.getEntriesByType('resource').map(e => e.name)")
    assert all(name.startswith("data:") for name in resources), resources
    requested = _requested_urls(browser)
    assert url in requested
    others = [u for u in requested if u != url and not u.startswith("data:")]
    assert others == []

    # The claim text that carries script and HTML is shown as text and never ran.
    with pytest.raises(NoAlertPresentException):
        _ = browser.switch_to.alert.text
    assert browser.execute_script("return window.__pwned") is None
    assert "PWNED" not in browser.title
    assert browser.execute_script("return document.scripts.length") == 0
    # The only images are the figures: SVG data URIs, drawn (a broken one has no width).
    images = browser.execute_script(
        "return Array.from(document.images).map(i => [i.src.slice(0, 26), i.naturalWidth])")
    assert images and all(src == "data:image/svg+xml;base64," and width > 0
                          for src, width in images), images
    text = browser.execute_script("return document.body.textContent")
    assert '<script>window.__pwned=1;document.title="PWNED";alert(1)</script>' in text
    assert '<img src=x onerror="window.__pwned=2">' in text


def test_drill_down_needs_no_javascript(browser: webdriver.Chrome, report: Path) -> None:
    _emulate(browser, 1280)
    browser.get(report.as_uri())
    article = browser.find_element(By.CSS_SELECTOR, "article.claim")
    summary = article.find_element(By.XPATH, ".//details[summary[starts-with(., 'Claim file')]]")
    pre = summary.find_element(By.TAG_NAME, "pre")
    assert not pre.is_displayed()
    summary.find_element(By.TAG_NAME, "summary").click()
    assert pre.is_displayed() and "id: pi-sweeps-550" in pre.text


def test_phone_width_has_no_horizontal_overflow(browser: webdriver.Chrome, report: Path,
                                                tmp_path: Path) -> None:
    _emulate(browser, 375, 812)
    browser.get(report.as_uri())
    inner, scroll, body = browser.execute_script(
        "return [window.innerWidth, document.documentElement.scrollWidth,"
        " document.body.scrollWidth]")
    assert inner == 375
    assert scroll <= inner and body <= inner, (inner, scroll, body)
    shot = _screenshot(browser, tmp_path / "report-phone.png", 375)
    print(f"phone screenshot: {shot}")
    assert browser.find_element(By.ID, "summary").is_displayed()
    # The claims table becomes one card per claim: it never scrolls sideways either.
    wrap = browser.find_element(By.CSS_SELECTOR, "#claims .table-wrap")
    assert browser.execute_script("return arguments[0].scrollWidth <= arguments[0].clientWidth",
                                  wrap)
    # So does the choices table (found from outside: its reasons were scrolled off-screen).
    choices = browser.find_element(By.CSS_SELECTOR, "#choices .table-wrap")
    assert browser.execute_script("return arguments[0].scrollWidth <= arguments[0].clientWidth",
                                  choices)
    # Every cell of it is inside the viewport, its label shown above its value.
    right = browser.execute_script(
        "return Math.max(...[...document.querySelectorAll('#claims td')]"
        ".map(td => td.getBoundingClientRect().right))")
    assert right <= inner, right
    label = browser.execute_script(
        "return getComputedStyle(document.querySelector('#claims td[data-label]'), '::before')"
        ".content")
    assert label == '"Verdict"', label
    # A choice's card names its cells (found from outside: a value "0.5" and an alternative
    # "0.1" with nothing to tell them apart).
    labels = browser.execute_script(
        "return [...document.querySelectorAll('#choices tbody tr:first-child td')]"
        ".map(td => getComputedStyle(td, '::before').content)")
    assert labels == ['"Domain"', '"Choice"', '"Value"', '"Alternatives"', '"Reason"'], labels


@pytest.mark.parametrize("width", [1366, 390])
def test_an_all_of_claims_evidence_stays_readable(browser: webdriver.Chrome, tmp_path: Path,
                                                  width: int) -> None:
    # Found from outside: the label column was as wide as its longest "Part: <label>", so
    # the values were squeezed into 0-45 px, one letter per line, and the phone page scrolled.
    from dataclasses import replace

    from audit.results import Evidence, Part

    results = load_results(DATA / "report_fixture_results.json")
    long = "Q-learning reaches the goal in every run at 20×20 and at every slip tried so far"
    parts = tuple(Part(label=f"{long} ({i})", kind="value", verdict="reproduced", observed=1.0,
                       band=(0.9, 1.0), reason="95 % CI [0.95, 1] inside the band [0.9, 1]",
                       evidence=Evidence(ci=(0.95, 1.0), ci_method="Wilson"))
                  for i in range(6))
    claims = [replace(c, evidence=replace(c.evidence, parts=parts)) if c.kind == "all" else c
              for c in results.claims]
    out = tmp_path / "rep"
    write_report(replace(results, claims=tuple(claims)),
                 pd.read_csv(DATA / "report_fixture_runs.csv"), out)
    _emulate(browser, width, 900)
    browser.get((out / "index.html").as_uri())
    inner, scroll = browser.execute_script(
        "return [window.innerWidth, document.documentElement.scrollWidth]")
    assert scroll <= inner, (inner, scroll)
    widths = browser.execute_script(
        "return [...document.querySelectorAll('dl.evidence dt')]"
        ".filter(dt => dt.textContent.includes('every slip tried'))"
        ".map(dt => dt.nextElementSibling.getBoundingClientRect().width)")
    assert widths and min(widths) >= 200, widths


# Cached SVG is untrusted: anyone who can write the cache folder writes these. Each passes
# the figure entry's shape check (it starts with <svg and ends with </svg>).
MALICIOUS_SVG = (
    # HTML after the SVG: as page markup, the refresh navigated away despite the CSP.
    '<svg xmlns="http://www.w3.org/2000/svg"></svg>'
    '<meta http-equiv="refresh" content="0;url=https://example.invalid/moved">'
    '<base href="https://example.invalid/"><form action="https://example.invalid/f">'
    '<button id="pwn">go</button></form><svg xmlns="http://www.w3.org/2000/svg"></svg>',
    # Script and navigation inside the SVG itself.
    '<svg xmlns="http://www.w3.org/2000/svg" onload="top.__pwned=4">'
    '<script>top.__pwned=5;top.document.title="PWNED";top.location="https://example.invalid/"'
    '</script><a href="https://example.invalid/a"><rect width="99" height="99"/></a></svg>',
)


@pytest.mark.parametrize("svg", MALICIOUS_SVG, ids=["html-after-svg", "script-in-svg"])
def test_a_malicious_cached_figure_neither_navigates_nor_runs_script(
        browser: webdriver.Chrome, tmp_path: Path, svg: str) -> None:
    from audit import engine, spec

    claims = spec.load_claims([DATA / "toy_claims"])

    def report(out: Path) -> None:
        drawn: dict = {}
        results, runs = engine.verify(claims, cache=Cache(tmp_path / "c"), jobs=1,
                                      on_figures=drawn.update)
        write_report(results, runs, out, figures=drawn)

    report(tmp_path / "cold")
    store = Cache(tmp_path / "c" / "figures")
    keys = [p.stem for p in (tmp_path / "c" / "figures").rglob("*.json")]
    assert keys
    for key in keys:  # every figure entry now holds the attacker's markup
        store.put(key, {"svg": svg})
    report(tmp_path / "warm")
    page = tmp_path / "warm" / "index.html"

    _emulate(browser, 1280)
    _requested_urls(browser)
    browser.get(page.as_uri())
    # A meta refresh of 0 s fires as soon as the page is parsed; give it the chance to.
    browser.execute_async_script("setTimeout(arguments[arguments.length - 1], 1500)")
    assert browser.current_url == page.as_uri()
    with pytest.raises(NoAlertPresentException):
        _ = browser.switch_to.alert.text
    assert browser.execute_script("return window.__pwned") is None
    assert "PWNED" not in browser.title
    assert browser.execute_script("return document.scripts.length") == 0
    assert browser.find_elements(By.ID, "pwn") == []  # no attacker markup in the page
    assert browser.find_elements(By.CSS_SELECTOR, "form, base, meta[http-equiv=refresh]") == []
    assert not [u for u in _requested_urls(browser) if "example.invalid" in u]
    # ... because the figures are images, each of them one of the entries served.
    assert page.read_text(encoding="utf-8").count("data:image/svg+xml;base64,") >= len(keys)
