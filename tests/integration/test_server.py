"""The console on a real uvicorn on loopback, with real HTTP and WebSocket clients."""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Iterator
from typing import Any

import httpx
import numpy as np
import pytest
from websockets.exceptions import ConnectionClosed, InvalidStatus
from websockets.sync.client import connect

from server.telemetry import TelemetrySample
from tests.integration.console_server import TOKEN, RunningConsole, wait_for_state

HOME = [0.0, 0.0, 1.4986]  # the simulated robot starts vertical, mid-range


@pytest.fixture
def api(console: RunningConsole) -> Iterator[httpx.Client]:
    with console.client() as client:
        yield client
        # leave the console as the next test expects it: no e-stop, no lease, passive spine
        state = client.get("/api/state").json()
        if state["estop"]:
            client.post("/api/estop/reset")
        if state["lease_holder"]:
            client.request("DELETE", "/api/lease", json={"client": state["lease_holder"]})
        client.patch("/api/config", json={"spine_mode": "passive", "load_kg": 0.0})


def _distance(a: list[float], b: list[float]) -> float:
    return float(np.linalg.norm(np.subtract(a, b)))


# ------------------------------------------------------------------------------ access
def test_health_needs_no_token_and_reports_the_loop(console: RunningConsole) -> None:
    with console.client(token=None) as anonymous:
        health = anonymous.get("/api/health")
    assert health.status_code == 200
    body = health.json()
    assert set(body) == {"status", "robot", "connected", "tick_hz", "uptime_s"}
    assert body["robot"] == "sim"
    assert body["connected"] is True
    assert body["tick_hz"] == 500.0


@pytest.mark.parametrize("path", ["/api/state", "/api/config", "/api/schema/telemetry", "/docs"])
def test_every_other_route_needs_the_token(console: RunningConsole, path: str) -> None:
    with console.client(token=None) as anonymous:
        assert anonymous.get(path).status_code == 401
    with console.client(token="wrong") as wrong:
        assert wrong.get(path).status_code == 401
    with console.client(token=None) as by_query:
        assert by_query.get(path, params={"token": TOKEN}).status_code == 200
    with httpx.Client(base_url=console.base_url, cookies={"spar_token": TOKEN}) as by_cookie:
        assert by_cookie.get(path).status_code == 200


def test_foreign_host_and_origin_are_refused(api: httpx.Client) -> None:
    """DNS rebinding (another name for this machine) and cross-site pages are refused."""
    assert api.get("/api/state", headers={"Host": "evil.example:8000"}).status_code == 400
    refused = api.put(
        "/api/setpoint",
        json={"position_m": [0.1, 0, 1.5]},
        headers={"Origin": "http://evil.example"},
    )
    assert refused.status_code == 403
    own = api.get("/api/state", headers={"Origin": f"http://127.0.0.1:{api.base_url.port}"})
    assert own.status_code == 200


# ------------------------------------------------------------------------------ state and schema
def test_state_is_a_valid_telemetry_sample(api: httpx.Client) -> None:
    state = api.get("/api/state").json()
    TelemetrySample.model_validate(state)  # extra="forbid": no field the schema lacks
    schema = api.get("/api/schema/telemetry").json()
    assert set(schema["properties"]) == set(state)
    assert schema["title"] == "spar.TelemetrySample"


def test_loop_runs_at_its_tick_rate(api: httpx.Client) -> None:
    first = api.get("/api/state").json()
    time.sleep(1.0)
    second = api.get("/api/state").json()
    rate = (second["seq"] - first["seq"]) / (second["t_s"] - first["t_s"])
    assert rate == pytest.approx(500.0, rel=0.01)  # one sample per tick, in robot time
    assert second["loop_compute_ms"] < 2.0


# ------------------------------------------------------------------------------ setpoints
def test_setpoint_moves_the_endpoint_there(api: httpx.Client) -> None:
    target = [0.15, -0.05, 1.6]
    reply = api.put("/api/setpoint", json={"position_m": target})
    assert reply.status_code == 200
    assert reply.json()["accepted"]["position_m"] == target
    state = wait_for_state(api, lambda s: _distance(s["endpoint_m"], target) < 0.01)
    # within 1 cm: the cables stretch ≈ 5 mm under the 25 lbf spine force
    assert _distance(state["endpoint_m"], target) < 0.01
    assert state["setpoint_m"] == pytest.approx(target)


@pytest.mark.parametrize(
    ("target", "reason"),
    [
        ([0.0, 0.0, 2.5], "spine_too_long"),
        ([0.0, 0.0, 0.5], "spine_too_short"),
        ([1.5, 0.0, 0.5], "angle_over_limit"),
        ([0.3, 0.0, -0.5], "below_base_plane"),
    ],
)
def test_a_setpoint_outside_the_workspace_is_refused_and_moves_nothing(
    api: httpx.Client, target: list[float], reason: str
) -> None:
    api.put("/api/setpoint", json={"position_m": HOME})
    before = wait_for_state(api, lambda s: _distance(s["setpoint_m"], HOME) < 1e-9)
    reply = api.put("/api/setpoint", json={"position_m": target})
    assert reply.status_code == 422
    detail = reply.json()["detail"]
    assert detail["reason"] == reason
    assert detail["message"]
    if reason != "below_base_plane":
        nearest = detail["nearest_m"]
        assert api.put("/api/setpoint", json={"position_m": nearest}).status_code == 200
        api.put("/api/setpoint", json={"position_m": HOME})
    time.sleep(0.2)
    after = api.get("/api/state").json()
    assert after["setpoint_m"] == pytest.approx(before["setpoint_m"], abs=1e-9)


def test_an_infeasible_load_is_refused(api: httpx.Client) -> None:
    """A point the 25 lbf passive spine cannot keep taut with a heavy load (ch 4, item 4)."""
    assert api.patch("/api/config", json={"load_kg": 2.0}).status_code == 200
    far = [1.6, 0.0, 1.05]  # 2 m, 57° from vertical
    reply = api.put("/api/setpoint", json={"position_m": far})
    assert reply.status_code == 422
    assert reply.json()["detail"]["reason"] in ("infeasible_tension", "motor_current")


@pytest.mark.parametrize(
    "body",
    [
        {"position_m": [0.1, 0.2]},
        {"position_m": [0.1, 0.2, "x"]},
        {"position_m": [0.1, 0.2, 1.5], "speed": 3},
        {},
    ],
)
def test_malformed_setpoints_get_422(api: httpx.Client, body: dict[str, Any]) -> None:
    reply = api.put("/api/setpoint", json=body)
    assert reply.status_code == 422
    assert "detail" in reply.json()


# ------------------------------------------------------------------------------ e-stop
def test_estop_latches_and_reset_restores_control(api: httpx.Client) -> None:
    assert api.post("/api/estop").json() == {"estop": True}
    state = wait_for_state(api, lambda s: s["mode"] == "estopped")
    assert state["estop"] is True
    refused = api.put("/api/setpoint", json={"position_m": [0.1, 0.0, 1.5]})
    assert refused.status_code == 409
    assert refused.json()["detail"]["reason"] == "estopped"
    time.sleep(0.3)
    assert api.get("/api/state").json()["estop"] is True  # latched: it stays
    assert api.post("/api/estop/reset").status_code == 200
    assert api.post("/api/estop/reset").status_code == 409  # nothing to reset
    assert api.put("/api/setpoint", json={"position_m": [0.1, 0.0, 1.5]}).status_code == 200


# ------------------------------------------------------------------------------ config
def test_config_patch_is_validated_and_atomic(api: httpx.Client) -> None:
    before = api.get("/api/config").json()
    bad = api.patch("/api/config", json={"load_kg": 1.0, "spine_force_n": 500.0})
    assert bad.status_code == 422
    assert "spine_force_n" in json.dumps(bad.json())
    assert api.get("/api/config").json() == before  # nothing half-applied
    assert api.patch("/api/config", json={"nonsense": 1}).status_code == 422
    good = api.patch("/api/config", json={"spine_mode": "active", "spine_force_n": 100.0})
    assert good.status_code == 200
    assert good.json()["spine_mode"] == "active"
    state = wait_for_state(api, lambda s: abs(s["spine_force_n"] - 100.0) < 2.0)
    assert state["spine_mode"] == "active"
    assert state["spine_force_n"] == pytest.approx(100.0, rel=0.02)


# ------------------------------------------------------------------------------ WebSockets
def _ws(console: RunningConsole, path: str, query: str = "") -> Any:
    return connect(f"{console.ws_url}{path}?token={TOKEN}{query}", open_timeout=10)


def test_telemetry_stream_has_contiguous_seq_or_counts_the_gap(console: RunningConsole) -> None:
    with _ws(console, "/ws/telemetry", "&rate_hz=500") as ws:
        messages = [json.loads(ws.recv(timeout=5)) for _ in range(200)]
    for previous, current in itertools.pairwise(messages):
        assert current["seq"] == previous["seq"] + 1 + current["missed"]
    assert sum(m["missed"] for m in messages[1:]) < 0.5 * len(messages)
    TelemetrySample.model_validate({k: v for k, v in messages[-1].items() if k != "missed"})


def test_telemetry_rate_and_fields(console: RunningConsole) -> None:
    with _ws(console, "/ws/telemetry", "&rate_hz=20&fields=endpoint_m,cable_tension_n") as ws:
        messages = [json.loads(ws.recv(timeout=5)) for _ in range(10)]
    assert set(messages[0]) == {"seq", "t_s", "missed", "endpoint_m", "cable_tension_n"}
    # robot time between samples, not wall clock (this machine is noisy): 50 ms ± 5 ticks
    periods = [b["t_s"] - a["t_s"] for a, b in itertools.pairwise(messages)]
    assert sorted(periods)[len(periods) // 2] == pytest.approx(1 / 20, abs=0.01)
    assert messages[-1]["missed"] > 10  # 500 Hz ticks sampled at 20 Hz: the skipped ones counted


@pytest.mark.parametrize(
    ("query", "reason"),
    [
        ("&rate_hz=0", "rate_hz must be a number in (0, 500]"),
        ("&rate_hz=fast", "rate_hz must be a number in (0, 500]"),
        ("&fields=endpoint_m,flux", "unknown fields: flux"),
    ],
)
def test_a_bad_telemetry_query_is_refused_with_a_reason(
    console: RunningConsole, query: str, reason: str
) -> None:
    with _ws(console, "/ws/telemetry", query) as ws, pytest.raises(ConnectionClosed) as closed:
        ws.recv(timeout=5)
    assert closed.value.rcvd is not None
    assert closed.value.rcvd.code == 1008
    assert closed.value.rcvd.reason == reason


@pytest.mark.parametrize("path", ["/ws/telemetry", "/ws/teleop"])
def test_websockets_need_the_token(console: RunningConsole, path: str) -> None:
    for query in ("", "?token=wrong"):
        with pytest.raises(InvalidStatus) as refused:
            connect(f"{console.ws_url}{path}{query}", open_timeout=10)
        assert refused.value.response.status_code == 403


def test_teleop_lease_setpoint_and_deadman(console: RunningConsole, api: httpx.Client) -> None:
    with (
        _ws(console, "/ws/teleop", "&client=alice") as alice,
        _ws(console, "/ws/teleop", "&client=bob") as bob,
    ):
        alice.send(json.dumps({"type": "setpoint", "position_m": [0.1, 0.0, 1.5]}))
        assert json.loads(alice.recv(timeout=5))["reason"] == "lease"  # take it first
        alice.send(json.dumps({"type": "lease", "action": "acquire"}))
        assert json.loads(alice.recv(timeout=5)) == {
            "type": "lease",
            "holder": "alice",
            "yours": True,
        }
        bob.send(json.dumps({"type": "lease", "action": "acquire"}))
        assert json.loads(bob.recv(timeout=5))["reason"] == "lease"
        # another client over REST is refused while alice holds the lease
        refused = api.put(
            "/api/setpoint", json={"position_m": HOME}, headers={"X-Spar-Client": "carol"}
        )
        assert refused.status_code == 409
        # alice streams a fast move, then goes silent halfway; the telemetry (robot time,
        # every tick) shows when the setpoint comes to rest
        samples: list[dict[str, Any]] = []
        with _ws(console, "/ws/telemetry", "&fields=setpoint_m") as stream:
            target = [0.4, 0.0, 1.45]
            alice.send(json.dumps({"type": "setpoint", "position_m": target}))
            ack = json.loads(alice.recv(timeout=5))
            assert ack["type"] == "ack"
            deadline = time.monotonic() + 2.0
            while time.monotonic() < deadline:
                samples.append(json.loads(stream.recv(timeout=5)))
        last_message = next(s for s in samples if s["seq"] >= ack["seq"])
        moving = [
            b
            for a, b in itertools.pairwise(samples)
            if _distance(a["setpoint_m"], b["setpoint_m"]) > 1e-9
        ]
        assert moving, "the setpoint never moved"
        stopped_after_s = moving[-1]["t_s"] - last_message["t_s"]
        assert stopped_after_s < 0.5  # the deadman stops motion within 0.5 s of silence
        assert _distance(samples[-1]["setpoint_m"], target) > 0.05  # it stopped short
        alice.send(json.dumps({"type": "nonsense"}))
        assert json.loads(alice.recv(timeout=5))["reason"] == "malformed"
        alice.send(json.dumps({"type": "estop"}))
        reply = json.loads(alice.recv(timeout=5))
        assert (reply["type"], reply["to"]) == ("ack", "estop")
    # the server releases the lease when it sees alice's socket close, a moment after the e-stop
    state = wait_for_state(api, lambda s: s["estop"] and s["lease_holder"] is None)
    assert state["estop"] is True
    assert state["lease_holder"] is None  # released when alice disconnected


def test_teleop_schema_is_served(api: httpx.Client) -> None:
    schema = api.get("/api/schema/teleop").json()
    names = json.dumps(schema["client_to_server"])
    for kind in ("setpoint", "estop", "lease", "heartbeat"):
        assert f'"{kind}"' in names
    assert "ack" in json.dumps(schema["server_to_client"])


def test_telemetry_default_rate_comes_from_the_config(
    console: RunningConsole, api: httpx.Client
) -> None:
    assert api.get("/api/config").json()["telemetry_rate_hz"] == 50.0
    assert api.patch("/api/config", json={"telemetry_rate_hz": 10.0}).status_code == 200
    with _ws(console, "/ws/telemetry") as ws:
        first = json.loads(ws.recv(timeout=5))
        second = json.loads(ws.recv(timeout=5))
    assert second["t_s"] - first["t_s"] == pytest.approx(0.1, abs=0.03)
    assert api.patch("/api/config", json={"telemetry_rate_hz": 5000.0}).status_code == 422
    api.patch("/api/config", json={"telemetry_rate_hz": 50.0})
