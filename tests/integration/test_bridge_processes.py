"""``spar emulate`` and ``spar serve --robot tcp://…`` as separate processes (issue 6's proof).

The same setpoint step is run on the console with its in-process simulated robot and on the
console bridged to the emulator; the cable lengths in the telemetry must agree.
"""

from __future__ import annotations

import itertools
import json
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
from websockets.sync.client import connect

from server.child_process import spar_child
from tests.integration.console_server import wait_for_state

TOKEN = "process-token-0123456789"
STEP_M = [0.1, 0.0, 0.0]
RECORD_S = 3.0
PERIOD_S = 0.002


@contextmanager
def _emulator(port: int = 0) -> Iterator[tuple[subprocess.Popen[str], int]]:
    with spar_child("emulate", "--listen", f"tcp://127.0.0.1:{port}") as (child, where):
        yield child, int(where.rsplit(":", 1)[1])


@contextmanager
def _console(robot: str, recordings: Path) -> Iterator[str]:
    args = ["serve", "--port", "0", "--token", TOKEN, "--robot", robot]
    with spar_child(*args, "--recordings-dir", str(recordings)) as (_, url):
        yield url.split("/?", 1)[0]


def _client(base_url: str) -> httpx.Client:
    return httpx.Client(
        base_url=base_url, headers={"Authorization": f"Bearer {TOKEN}"}, timeout=10.0
    )


def _step_response(base_url: str, robot: str) -> dict[int, list[float]]:
    """Cable lengths (m) by console tick from the step's first tick, for ``RECORD_S``."""
    with _client(base_url) as api:
        assert api.get("/api/health").json()["robot"] == robot
        state = wait_for_state(api, lambda s: not s["faults"] and not s["estop"], 20.0)
        assert not state["faults"], state
        assert not state["estop"], state
        home = state["setpoint_m"]
        target = [h + d for h, d in zip(home, STEP_M, strict=True)]
        ws_url = base_url.replace("http", "ws", 1)
        query = f"token={TOKEN}&rate_hz=500&fields=t_s,setpoint_m,cable_length_m"
        lengths: dict[int, list[float]] = {}
        with connect(f"{ws_url}/ws/telemetry?{query}", open_timeout=10) as ws:
            assert api.put("/api/setpoint", json={"position_m": target}).status_code == 200
            start_tick = None
            while start_tick is None or (lengths and max(lengths) < RECORD_S / PERIOD_S):
                sample = json.loads(ws.recv(timeout=5))
                tick = round(sample["t_s"] / PERIOD_S)
                if start_tick is None and abs(sample["setpoint_m"][0] - home[0]) > 1e-9:
                    start_tick = tick - 1
                if start_tick is not None:
                    lengths[tick - start_tick] = sample["cable_length_m"]
    return lengths


def test_the_bridged_robot_steps_like_the_simulated_one(tmp_path: Path) -> None:
    with _console("sim", tmp_path) as base_url:
        simulated = _step_response(base_url, "sim")
    with _emulator() as (_, port):
        robot = f"tcp://127.0.0.1:{port}"
        with _console(robot, tmp_path) as base_url:
            bridged = _step_response(base_url, robot)
    ticks = sorted(set(simulated) & set(bridged))
    # the WebSocket skips samples when a client lags (it is telemetry, not a log): ask for
    # the response sampled at least every 10 ms over the whole step
    assert ticks[0] < 5
    assert ticks[-1] > 0.9 * RECORD_S / PERIOD_S
    assert max(b - a for a, b in itertools.pairwise(ticks)) <= 5
    moved = max(abs(a - b) for a, b in zip(simulated[ticks[-1]], simulated[ticks[0]], strict=True))
    assert moved > 0.01  # a real step: 0.1 m sideways at 1.5 m pays out ≈ 17 mm of cable
    worst = max(abs(a - b) for t in ticks for a, b in zip(simulated[t], bridged[t], strict=True))
    # the bridged controller takes each reference at its next tick and its feedback reaches
    # the console a tick later: ≤ 2 ticks (4 ms) behind, at ≤ 0.25 m/s of cable ⇒ ≤ 1 mm
    assert worst < 1e-3, worst
    final = max(abs(a - b) for a, b in zip(simulated[ticks[-1]], bridged[ticks[-1]], strict=True))
    assert final < 2e-4  # settled: the same servo loops behind the same references


def test_killing_the_emulator_process_faults_and_a_new_one_recovers(tmp_path: Path) -> None:
    with (
        _emulator() as (child, port),
        _console(f"tcp://127.0.0.1:{port}", tmp_path) as url,
        _client(url) as api,
    ):
        assert api.get("/api/health").json()["robot"] == f"tcp://127.0.0.1:{port}"
        before = wait_for_state(api, lambda s: not s["faults"] and not s["estop"], 20.0)
        child.kill()
        faulted = wait_for_state(api, lambda s: s["estop"], 5.0)
        # within 10× the 50 ms timeout of the console's own (robot) time, polling included: a
        # loaded machine slows the wall clock's view of it, not the console's
        assert faulted["t_s"] - before["t_s"] < 0.5
        assert "link_lost" in (faulted["estop_reason"] or "")
        with _emulator(port):
            wait_for_state(api, lambda s: "link_lost" not in s["faults"], 20.0)
            assert api.post("/api/estop/reset").status_code == 200
            state = wait_for_state(api, lambda s: not s["estop"] and not s["faults"], 5.0)
            assert not state["estop"]
            target = [0.05, 0.0, 1.5]
            assert api.put("/api/setpoint", json={"position_m": target}).status_code == 200
            moved = wait_for_state(api, lambda s: abs(s["endpoint_m"][0] - 0.05) < 0.01, 5.0)
            assert abs(moved["endpoint_m"][0] - 0.05) < 0.01
