"""``spar serve --robot tcp://…``: the console driving the emulated controller over TCP."""

from __future__ import annotations

import socket
from collections.abc import Iterator

import pytest

import server.app
from hardware_bridge.emulator import Emulator
from sim.presets import thesis
from tests.integration.console_server import RunningConsole, running_console, wait_for_state


@pytest.fixture
def bridged() -> Iterator[tuple[RunningConsole, Emulator]]:
    emulator = Emulator(port=0).start()
    with running_console(robot=f"tcp://127.0.0.1:{emulator.port}") as console:
        yield console, emulator
    emulator.stop()


def test_a_reachable_robot_starts_connected_and_not_estopped(
    bridged: tuple[RunningConsole, Emulator],
) -> None:
    console, _ = bridged  # the loop's first tick waited for the first feedback
    with console.client() as api:
        first = api.get("/api/state").json()
        assert first["faults"] == []
        assert first["estop"] is False, first["estop_reason"]
        assert api.get("/api/health").json()["connected"] is True


def test_an_absent_robot_starts_estopped_and_not_connected(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(server.app, "ROBOT_CONNECT_TIMEOUT_S", 0.3)
    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with running_console(robot=f"tcp://127.0.0.1:{port}") as console, console.client() as api:
        state = wait_for_state(api, lambda s: s["estop"], 5.0)
        assert "link_lost" in (state["estop_reason"] or "")
        assert api.get("/api/health").json()["connected"] is False
        assert api.put("/api/setpoint", json={"position_m": [0.0, 0.0, 1.5]}).status_code == 409


def test_a_setpoint_moves_the_emulated_endpoint(bridged: tuple[RunningConsole, Emulator]) -> None:
    console, emulator = bridged
    with console.client() as api:
        wait_for_state(api, lambda s: not s["faults"] and not s["estop"], 10.0)
        assert api.get("/api/health").json()["robot"].startswith("tcp://")
        params = thesis()  # the console's CONFIG reached the controller
        assert emulator.limits == pytest.approx(
            (
                params.geometry.cable_length_min_m,
                params.geometry.cable_length_max_m,
                params.spine.active_force_max_n,
            ),
            rel=1e-6,
        )
        target = [0.1, 0.0, 1.5]
        assert api.put("/api/setpoint", json={"position_m": target}).status_code == 200
        state = wait_for_state(api, lambda s: abs(s["endpoint_m"][0] - 0.1) < 0.01, 5.0)
    assert abs(state["endpoint_m"][0] - 0.1) < 0.01  # from the controller's cable lengths
    # the emulated robot itself: within 2 cm — its cables stretch ≈ 5 mm each under the spine
    # force, which the kinematics of the measured (paid-out) lengths cannot see
    assert abs(emulator.robot.endpoint_m[0] - 0.1) < 0.02


def test_killing_the_controller_faults_and_a_restart_recovers_after_reset(
    bridged: tuple[RunningConsole, Emulator],
) -> None:
    console, emulator = bridged
    with console.client() as api:
        wait_for_state(api, lambda s: not s["faults"], 10.0)
        port = emulator.port
        emulator.stop()  # the controller goes away
        faulted = wait_for_state(api, lambda s: s["estop"], 2.0)
        assert faulted["estop"] is True
        assert "link_lost" in (faulted["estop_reason"] or "")
        assert api.put("/api/setpoint", json={"position_m": [0.0, 0.0, 1.5]}).status_code == 409
        restarted = Emulator(port=port).start()  # the controller comes back on the same port
        try:
            wait_for_state(api, lambda s: "link_lost" not in s["faults"], 10.0)
            assert api.post("/api/estop/reset").status_code == 200
            state = wait_for_state(api, lambda s: not s["estop"] and not s["faults"], 5.0)
            assert state["estop"] is False
            assert (
                api.put("/api/setpoint", json={"position_m": [0.05, 0.0, 1.5]}).status_code == 200
            )
            moved = wait_for_state(api, lambda s: abs(s["endpoint_m"][0] - 0.05) < 0.01, 5.0)
            assert abs(moved["endpoint_m"][0] - 0.05) < 0.01  # control resumed, no restart
        finally:
            restarted.stop()


def test_estop_reaches_the_controller(bridged: tuple[RunningConsole, Emulator]) -> None:
    console, _ = bridged
    with console.client() as api:
        wait_for_state(api, lambda s: not s["faults"], 10.0)
        api.post("/api/estop")
        state = wait_for_state(api, lambda s: "controller_estop" in s["warnings"], 2.0)
        assert "controller_estop" in state["warnings"]  # acknowledged and held by the controller
