"""The dashboard's Analysis view in real Chromium against a real console on loopback."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from playwright.sync_api import Browser, Page

from tests.browser.conftest import ARTIFACTS
from tests.browser.test_dashboard import Watched
from tests.integration.console_server import TOKEN, RunningConsole, running_console

RENDERS = "(window.sparAnalysis ? window.sparAnalysis.renders : 0)"


@pytest.fixture(scope="module")
def console() -> Iterator[RunningConsole]:
    with running_console() as running:
        yield running


def _open(browser: Browser, console: RunningConsole, width: int, height: int) -> Watched:
    context = browser.new_context(viewport={"width": width, "height": height})
    watched = Watched(context.new_page())
    watched.page.goto(f"{console.base_url}/?token={TOKEN}")
    watched.page.wait_for_function("document.getElementById('link').textContent === 'live'")
    return watched


@pytest.fixture
def dashboard(browser: Browser, console: RunningConsole) -> Iterator[Watched]:
    watched = _open(browser, console, 1280, 800)
    yield watched
    watched.page.context.close()
    with console.client() as api:  # leave the console as the next test expects it
        api.patch("/api/config", json={"load_kg": 0.0, "spine_mode": "passive"})


def _show_analysis(page: Page) -> None:
    page.click("#view-analysis")
    page.wait_for_function(f"{RENDERS} >= 1", timeout=15000)


def _api(console: RunningConsole) -> dict[str, Any]:
    with console.client() as api:
        reply = api.get("/api/analysis")
    assert reply.status_code == 200, reply.text
    body: dict[str, Any] = reply.json()
    return body


def _table(page: Page) -> list[list[str]]:
    rows: list[list[str]] = page.eval_on_selector_all(
        "#modes-table tbody tr",
        "rows => rows.map(r => [...r.children].map(c => c.textContent))",
    )
    return rows


def _expected_table(body: dict[str, Any]) -> list[list[str]]:
    parallel, serial = body["modes"]["parallel"], body["modes"]["serial"]
    rows = []
    for k in range(max(len(parallel), len(serial))):
        row = [str(k + 1)]
        for modes in (parallel, serial):
            if k < len(modes):
                row += [f"{modes[k]['frequency_hz']:.2f}", f"{modes[k]['damping_ratio']:.3f}"]
            else:
                row += ["–", "–"]
        rows.append(row)
    return rows


def test_the_view_draws_every_chart_and_shows_the_apis_numbers(
    dashboard: Watched, console: RunningConsole
) -> None:
    page = dashboard.page
    assert page.is_hidden("#analysis")
    _show_analysis(page)
    assert page.get_attribute("#view-analysis", "aria-pressed") == "true"
    assert page.get_attribute("#view-operate", "aria-pressed") == "false"
    assert page.is_hidden(".plots")  # the operate panels make way; settings and e-stop stay
    assert page.is_visible(".settings")
    assert page.is_visible("#estop")

    body = _api(console)
    n_parallel, n_serial = len(body["modes"]["parallel"]), len(body["modes"]["serial"])
    n_angles = len(body["statics"]["curves"])
    series = page.evaluate(
        "Object.fromEntries(Object.entries(window.sparAnalysis.charts)"
        ".map(([k, c]) => [k, c.series.length]))"
    )
    assert series == {
        "modes": 1 + n_parallel + n_serial,
        "step": 1 + 5,
        "power": 1 + 2,
        "compliance": 1 + 2,
        "margin": 1 + n_angles + 1,
        "tension": 1 + n_angles,
    }
    assert page.locator("#analysis canvas").count() == 6
    assert _table(page) == _expected_table(body)
    assert page.evaluate("window.sparAnalysis.data.config_version") == body["config_version"]

    # every axis says what it is and in what unit
    labels = page.evaluate(
        "Object.values(window.sparAnalysis.charts).flatMap(c => c.axes.map(a => a.label))"
    )
    assert len(labels) == 12
    assert all("[" in label and "]" in label for label in labels), labels

    # the ellipses: the same units per pixel on both axes
    for key in ("power", "compliance"):
        scale = page.evaluate(
            f"""(() => {{ const c = window.sparAnalysis.charts.{key};
            return [(c.scales.x.max - c.scales.x.min) / c.bbox.width,
                    (c.scales.y.max - c.scales.y.min) / c.bbox.height]; }})()"""
        )
        assert scale[0] == pytest.approx(scale[1], rel=1e-6)

    step_rows = page.eval_on_selector_all(
        "#step-table tbody tr", "rows => rows.map(r => [...r.children].map(c => c.textContent))"
    )
    assert step_rows == [
        [robot, f"{body['step'][robot]['endpoint_magnitude']:.3f}",
         f"{body['step'][robot]['base_magnitude']:.3f}"]
        for robot in ("parallel", "serial")
    ]  # fmt: skip
    assert "no slack" in (page.text_content("#statics-summary") or "")

    overflow = page.evaluate("document.documentElement.scrollWidth - window.innerWidth")
    assert overflow <= 0
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "analysis-1280x800.png"), full_page=True)
    page.click("#view-operate")
    assert page.is_hidden("#analysis")
    assert page.is_visible(".plots")
    assert dashboard.errors == []
    assert dashboard.failed == []


def test_a_new_load_from_settings_recomputes_the_view(
    dashboard: Watched, console: RunningConsole
) -> None:
    page = dashboard.page
    _show_analysis(page)
    before = _table(page)
    renders = page.evaluate(RENDERS)
    page.fill("#load", "0.9")
    page.click("#settings-form button[type=submit]")
    page.wait_for_function("document.getElementById('settings-result').textContent === 'applied'")
    page.wait_for_function(
        f"{RENDERS} > {renders} && window.sparAnalysis.data.modes.load_kg === 0.9",
        timeout=10000,
    )
    after = _table(page)
    assert after != before
    assert float(after[0][1]) < float(before[0][1])  # the loaded first mode is lower
    body = _api(console)
    assert body["modes"]["load_kg"] == 0.9
    assert after == _expected_table(body)
    assert "load 0.90 kg" in (page.text_content("#statics-summary") or "")
    assert dashboard.errors == []
    assert dashboard.failed == []


def test_the_view_at_tablet_size(browser: Browser, console: RunningConsole) -> None:
    watched = _open(browser, console, 1024, 768)
    page = watched.page
    _show_analysis(page)
    page.wait_for_timeout(300)  # the resize observer has settled the chart widths
    overflow = page.evaluate("document.documentElement.scrollWidth - window.innerWidth")
    assert overflow <= 0
    widths = page.evaluate(
        "Object.values(window.sparAnalysis.charts).map(c => "
        "[c.width, c.root.parentElement.clientWidth])"
    )
    for width, room in widths:
        assert width <= room + 1
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "analysis-1024x768.png"), full_page=True)
    assert watched.errors == []
    watched.page.context.close()
