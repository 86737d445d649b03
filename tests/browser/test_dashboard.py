"""The dashboard in real Chromium against a real console on loopback (Playwright)."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from playwright.sync_api import Browser, ConsoleMessage, Page, Response

from server.scene import RobotScene
from tests.browser.conftest import ARTIFACTS
from tests.integration.console_server import TOKEN, RunningConsole, running_console

# Chromium's software renderer reports these as console warnings; they are not the page's
IGNORED = ("GL Driver Message", "THREE.Clock", "WebGL", "GPU stall")


@pytest.fixture(scope="module")
def console() -> Iterator[RunningConsole]:
    with running_console() as running:
        yield running


class Watched:
    """A page with its console errors and failed requests collected."""

    def __init__(self, page: Page) -> None:
        self.page = page
        self.errors: list[str] = []
        self.failed: list[str] = []
        page.on("console", self._console)
        page.on("pageerror", lambda error: self.errors.append(f"pageerror: {error}"))
        page.on("requestfailed", lambda request: self.failed.append(request.url))
        page.on("response", self._response)

    def _console(self, message: ConsoleMessage) -> None:
        if message.type == "error" and not any(text in message.text for text in IGNORED):
            self.errors.append(message.text)

    def _response(self, response: Response) -> None:
        if response.status >= 400:
            self.failed.append(f"{response.status} {response.url}")


@pytest.fixture
def dashboard(browser: Browser, console: RunningConsole) -> Iterator[Watched]:
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    page = context.new_page()
    watched = Watched(page)
    page.goto(f"{console.base_url}/?token={TOKEN}")
    page.wait_for_function("document.getElementById('link').textContent === 'live'")
    yield watched
    context.close()
    with console.client() as api:  # leave the console as the next test expects it
        api.post("/api/motion/stop")
        if api.get("/api/state").json()["estop"]:
            api.post("/api/estop/reset")


def _state(console: RunningConsole) -> dict[str, Any]:
    with console.client() as api:
        state: dict[str, Any] = api.get("/api/state").json()
    return state


def _take_control(page: Page) -> None:
    page.click("#take-lease")
    page.wait_for_function("document.getElementById('lease').textContent === 'you'")


def test_page_loads_with_the_printed_token_cleanly(
    dashboard: Watched, console: RunningConsole
) -> None:
    page = dashboard.page
    time.sleep(2.0)  # plots, the 3D view and the recordings list have all fetched
    assert dashboard.errors == []
    assert dashboard.failed == []
    assert page.text_content("#mode") == "idle"
    points = page.evaluate(
        "Object.fromEntries(Object.entries(window.sparPlots).map(([k, p]) => [k, p.points]))"
    )
    for name in ("tension", "spine", "error"):
        assert points[name] > 20, points  # the plots are receiving the stream
    scene: RobotScene = console.app.state.console.scene
    assert len(scene.server.get_clients()) >= 1  # the iframe's Viser client connected
    with httpx.Client(base_url=console.base_url) as anonymous:
        assert anonymous.get("/").status_code == 401  # and without the token, nothing


def test_x_slider_moves_the_endpoint(dashboard: Watched, console: RunningConsole) -> None:
    page = dashboard.page
    _take_control(page)
    before = _state(console)
    start = before["endpoint_m"]
    page.fill("#entry-x", "0.100")
    page.dispatch_event("#entry-x", "change")
    deadline = time.monotonic() + 10.0  # wall clock only bounds the wait; a loaded machine lags
    state = before
    while time.monotonic() < deadline:
        state = _state(console)
        if state["endpoint_m"][0] - start[0] > 0.08:
            break
        time.sleep(0.05)
    assert state["endpoint_m"][0] - start[0] > 0.08
    # within a second of robot time: most of the 10 cm (the prefilter's lag, 6.2 rad/s)
    assert state["t_s"] - before["t_s"] < 1.0
    page.wait_for_function(
        "parseFloat(document.getElementById('readout-endpoint').textContent) > 0.08",
        timeout=2000,
    )
    assert dashboard.errors == []


def test_slider_keyboard_nudge(dashboard: Watched, console: RunningConsole) -> None:
    page = dashboard.page
    _take_control(page)
    before = float(page.input_value("#slider-y"))
    page.focus("#slider-y")
    for _ in range(20):
        page.keyboard.press("ArrowRight")
    page.wait_for_timeout(1500)
    assert float(page.input_value("#slider-y")) == pytest.approx(before + 0.02, abs=1e-6)
    assert _state(console)["setpoint_m"][1] == pytest.approx(before + 0.02, abs=2e-3)


@pytest.mark.parametrize("how", ["button", "keyboard"])
def test_estop_latches_blocks_the_sliders_and_reset_restores(
    dashboard: Watched, console: RunningConsole, how: str
) -> None:
    page = dashboard.page
    _take_control(page)
    if how == "button":
        page.click("#estop")
    else:
        page.keyboard.press("Escape")
    page.wait_for_function("document.getElementById('mode').textContent === 'estopped'")
    held = _state(console)["setpoint_m"]
    page.fill("#entry-x", "0.15")
    page.dispatch_event("#entry-x", "change")
    page.wait_for_timeout(700)
    assert _state(console)["setpoint_m"] == pytest.approx(held, abs=1e-9)  # nothing moved
    assert page.text_content("#mode") == "estopped"  # latched
    page.click("#reset")
    assert page.is_visible("#reset-confirm")  # the reset takes a second, deliberate click
    assert _state(console)["estop"] is True
    page.click("#reset-confirm")
    page.wait_for_function("document.getElementById('mode').textContent !== 'estopped'")
    page.fill("#entry-x", "0.05")
    page.dispatch_event("#entry-x", "change")
    page.wait_for_timeout(800)
    assert _state(console)["setpoint_m"][0] == pytest.approx(0.05, abs=5e-3)


def test_circle_from_the_panel_validates_runs_and_traces(
    dashboard: Watched, console: RunningConsole
) -> None:
    page = dashboard.page
    page.select_option("#shape", "circle")
    page.fill("#radius", "0.15")
    page.fill("#frequency", "0.5")
    page.select_option("#plane", "yz")
    page.fill("#revolutions", "2")  # 4 s of robot time: enough polls even on a loaded machine
    page.click("#validate")
    page.wait_for_selector("#report .ok")
    assert page.is_enabled("#run")
    center = _state(console)["setpoint_m"]
    page.click("#run")
    radii = []
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline:
        state = _state(console)
        if state["mode"] == "trajectory" and (state["trajectory_progress"] or 0) > 0.2:
            y, z = state["endpoint_m"][1] - center[1], state["endpoint_m"][2] - center[2]
            radii.append((y * y + z * z) ** 0.5)
        if state["trajectory_id"] is None and radii:
            break
        time.sleep(0.05)
    assert len(radii) > 10
    assert max(abs(r - 0.15) for r in radii) < 0.03  # the endpoint traces the circle
    page.wait_for_function("document.getElementById('progress').value > 0.9")


def test_infeasible_upload_shows_violations_and_cannot_run(
    dashboard: Watched, tmp_path: Path
) -> None:
    page = dashboard.page
    spec = {
        "kind": "circle",
        "center_m": [0.0, 0.0, 1.9],
        "radius_m": 0.6,
        "frequency_hz": 0.1,
        "revolutions": 1,
        "plane": "yz",
    }
    upload = tmp_path / "too-big.json"
    upload.write_text(json.dumps(spec), encoding="utf-8")
    page.set_input_files("#upload", str(upload))
    page.wait_for_selector("#report .bad")
    items = page.locator("#violations li").all_text_contents()
    assert items
    assert any("spine_too_long" in item and "t = " in item for item in items)
    assert page.is_disabled("#run")


@pytest.mark.parametrize(("width", "height"), [(1280, 800), (1024, 768)])
def test_screenshot_and_layout(
    browser: Browser, console: RunningConsole, width: int, height: int
) -> None:
    """The full dashboard at a laptop and a tablet size: nothing overflows sideways, and the
    run saves a screenshot of each (``artifacts/``) to look at."""
    context = browser.new_context(viewport={"width": width, "height": height})
    page = context.new_page()
    page.goto(f"{console.base_url}/?token={TOKEN}")
    page.wait_for_function("document.getElementById('link').textContent === 'live'")
    page.wait_for_timeout(2500)
    overflow = page.evaluate("document.documentElement.scrollWidth - window.innerWidth")
    assert overflow <= 0
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"dashboard-{width}x{height}.png"), full_page=True)
    context.close()


def test_pause_and_resume_from_the_panel(dashboard: Watched, console: RunningConsole) -> None:
    page = dashboard.page
    page.select_option("#shape", "circle")
    page.fill("#radius", "0.1")
    page.fill("#frequency", "0.25")
    page.click("#validate")
    page.wait_for_selector("#report .ok")
    page.click("#run")
    page.wait_for_function("document.getElementById('progress').value > 0.2", timeout=10000)
    page.click("#pause")
    page.wait_for_function("document.getElementById('pause').textContent === 'Resume'")
    assert _state(console)["trajectory_paused"] is True
    page.click("#pause")
    page.wait_for_function("document.getElementById('pause').textContent === 'Pause'")
    page.wait_for_function("document.getElementById('progress').value > 0.9", timeout=15000)
