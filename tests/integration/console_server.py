"""A real console (uvicorn on loopback, its own thread) for the integration tests."""

from __future__ import annotations

import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx
import uvicorn
from fastapi import FastAPI

from server.app import ConsoleConfig, create_app
from sim.presets import thesis

TOKEN = "test-token-0123456789"


@dataclass(frozen=True)
class RunningConsole:
    base_url: str
    ws_url: str
    port: int
    app: FastAPI

    def client(self, *, token: str | None = TOKEN) -> httpx.Client:
        headers = {"Authorization": f"Bearer {token}"} if token else {}
        return httpx.Client(base_url=self.base_url, headers=headers, timeout=10.0)


@contextmanager
def running_console(
    tick_hz: float = 500.0, recordings_dir: Path | None = None, robot: str = "sim"
) -> Iterator[RunningConsole]:
    """Start a console on 127.0.0.1 (any free port) and stop it afterwards."""
    config = ConsoleConfig(
        params=thesis(),
        token=TOKEN,
        host="127.0.0.1",
        port=0,
        tick_hz=tick_hz,
        recordings_dir=recordings_dir or Path(tempfile.mkdtemp(prefix="spar-recordings-")),
        robot=robot,
    )
    app = create_app(config)
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30.0
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            raise RuntimeError("the console did not start")
        time.sleep(0.02)
    port = server.servers[0].sockets[0].getsockname()[1]
    try:
        yield RunningConsole(
            base_url=f"http://127.0.0.1:{port}", ws_url=f"ws://127.0.0.1:{port}", port=port, app=app
        )
    finally:
        server.should_exit = True
        thread.join(timeout=10.0)


def wait_for_state(api: httpx.Client, predicate: Any, timeout_s: float = 5.0) -> dict[str, Any]:
    """Poll ``/api/state`` every 50 ms until ``predicate(state)`` or the timeout; the last state."""
    deadline = time.monotonic() + timeout_s
    while True:
        state: dict[str, Any] = api.get("/api/state").json()
        if predicate(state) or time.monotonic() > deadline:
            return state
        time.sleep(0.05)
