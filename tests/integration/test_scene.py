"""The Viser scene through the console: its client page and its WebSocket behind the token."""

from __future__ import annotations

import time

import numpy as np
import pytest
import viser
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect
from websockets.typing import Subprotocol

from server.scene import RobotScene
from tests.integration.console_server import TOKEN, RunningConsole


def test_viser_client_is_served_behind_the_token(console: RunningConsole) -> None:
    with console.client(token=None) as anonymous:
        assert anonymous.get("/viser/").status_code == 401
        page = anonymous.get("/viser/", params={"token": TOKEN})
    assert page.status_code == 200
    assert "<title>Viser</title>" in page.text
    assert page.cookies.get("spar_token") == TOKEN  # the page's WebSocket carries it


def test_viser_websocket_is_relayed_behind_the_token(console: RunningConsole) -> None:
    protocol = Subprotocol(f"viser-v{viser.__version__}")
    with connect(
        f"{console.ws_url}/viser/?token={TOKEN}", subprotocols=[protocol], open_timeout=10
    ) as ws:
        assert ws.subprotocol == protocol
        backlog = ws.recv(timeout=10)
    assert isinstance(backlog, bytes)
    assert len(backlog) > 1000  # the scene's nodes: base, cables, spine, endpoint, workspace
    with pytest.raises(InvalidStatus) as refused:
        connect(f"{console.ws_url}/viser/", subprotocols=[protocol], open_timeout=10)
    assert refused.value.response.status_code == 403


def test_scene_follows_the_robot(console: RunningConsole) -> None:
    """The scene is drawn from the telemetry at ~30 Hz; its endpoint is where the robot is."""
    with console.client() as api:
        api.put("/api/setpoint", json={"position_m": [0.2, 0.1, 1.5]})
        time.sleep(2.0)
        state = api.get("/api/state").json()
    scene: RobotScene = console.app.state.console.scene  # the console's own scene object
    assert scene.frames > 30
    np.testing.assert_allclose(scene.endpoint.position, state["endpoint_m"], atol=5e-3)
    np.testing.assert_allclose(scene.cables.points[0][1], state["endpoint_m"], atol=5e-3)
