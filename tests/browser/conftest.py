"""Real Chromium for the dashboard tests: Debian's ``chromium``, driven by Playwright.

If ``/usr/bin/chromium`` is missing and the tests run as root (as CI does), it is installed
with apt; otherwise the browser tests are skipped with the reason.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import Browser, sync_playwright

CHROMIUM = Path("/usr/bin/chromium")
ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"
"""Screenshots the run saves (not committed)."""

# The machine's network is closed: keep Chromium from calling home (and failing) at start.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]


def _ensure_chromium() -> str | None:
    """None when Chromium is there (installing it if we may), else why it is not."""
    if CHROMIUM.exists():
        return None
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        return "Debian's chromium is not installed and these tests are not root to apt-get it"
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    for command in (["apt-get", "update", "-qq"], ["apt-get", "install", "-y", "-qq", "chromium"]):
        done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=900)
        if done.returncode != 0:
            return f"installing chromium failed: {done.stderr.strip()[-300:]}"
    return None if CHROMIUM.exists() else "chromium installed but /usr/bin/chromium is missing"


@pytest.fixture(scope="session")
def browser() -> Iterator[Browser]:
    reason = _ensure_chromium()
    if reason is not None:
        pytest.skip(reason)
    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield launched
        launched.close()
