"""``GET /api/analysis`` on a real console on loopback: the dashboard's Analysis view's data."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from typing import Any

import httpx
import numpy as np
import pytest

import server.app
from server.analysis_view import SECTION_POINTS, STEP_POINTS_MAX
from sim.chapter10 import linear_step
from sim.compliance import relative_compliance
from sim.effectiveness import lc_matrix, power_effectiveness, spine_frame
from sim.modes import parallel_modes
from sim.presets import thesis
from sim.serial import serial_modes
from sim.statics import LoadCase
from sim.statics_map import statics_map
from tests.integration.console_server import TOKEN, RunningConsole, running_console

PARAMS = thesis()


@pytest.fixture
def api(console: RunningConsole) -> Iterator[httpx.Client]:
    with console.client() as client:
        yield client
        client.patch(
            "/api/config",
            json={"spine_mode": "passive", "load_kg": 0.0, "gravity": True, "rate_feedback": True},
        )


def _analysis(api: httpx.Client) -> dict[str, Any]:
    reply = api.get("/api/analysis")
    assert reply.status_code == 200, reply.text
    body: dict[str, Any] = reply.json()
    return body


def test_fields_and_units(api: httpx.Client) -> None:
    body = _analysis(api)
    assert set(body) == {
        "config_version",
        "computed_at_unix_s",
        "cached",
        "pose",
        "modes",
        "step",
        "power",
        "compliance",
        "statics",
    }
    assert set(body["cached"]) == {"modes", "step", "statics"}
    assert abs(body["computed_at_unix_s"] - time.time()) < 60.0
    pose = body["pose"]
    assert set(pose) == {
        "endpoint_m",
        "spine_length_m",
        "spine_angle_rad",
        "base_angle_rad",
        "analysis_spine_length_m",
        "min_spine_force_n",
        "spine_force_n",
        "spine_force_margin_n",
    }
    assert len(pose["endpoint_m"]) == 3
    assert "vertical" in body["modes"]["model_note"]
    for robot in ("parallel", "serial"):
        step = body["step"][robot]
        assert step["robot"] == robot
        assert 100 < len(step["t_s"]) <= STEP_POINTS_MAX
        assert len(step["t_s"]) == len(step["theta1_rad"]) == len(step["theta1e_rad"])
        assert step["t_s"][0] == 0.0
    assert len(body["power"]["link_section"]) == SECTION_POINTS
    assert len(body["compliance"]["section"]) == SECTION_POINTS
    assert set(body["power"]["cable_points"]) == {"+radial", "-radial", "+beta", "-beta"}
    statics = body["statics"]
    assert len(statics["curves"]) >= 3
    for curve in statics["curves"]:
        assert len(curve["spine_force_margin_n"]) == len(statics["spine_length_m"])


def test_the_endpoint_is_documented_in_openapi(api: httpx.Client) -> None:
    schema = api.get("/openapi.json").json()
    get = schema["paths"]["/api/analysis"]["get"]
    assert get["responses"]["200"]["content"]["application/json"]["schema"] == {
        "$ref": "#/components/schemas/AnalysisResponse"
    }
    assert "503" in get["responses"]
    assert "spine_force_margin_n" in schema["components"]["schemas"]["StaticsCurve"]["properties"]


def test_values_match_the_sim_functions(api: httpx.Client) -> None:
    body = _analysis(api)
    x = np.array(body["pose"]["endpoint_m"])
    length = body["pose"]["analysis_spine_length_m"]
    assert length == pytest.approx(round(float(np.linalg.norm(x)), 2), abs=1e-9)

    for got, mode in zip(body["modes"]["parallel"], parallel_modes(PARAMS, length), strict=True):
        assert got["frequency_hz"] == pytest.approx(mode.frequency_hz, rel=1e-9)
        assert got["damping_ratio"] == pytest.approx(mode.damping_ratio, rel=1e-9)
        assert got["shape"] == pytest.approx(mode.shape, abs=1e-9)
    for got, mode in zip(body["modes"]["serial"], serial_modes(PARAMS, length), strict=True):
        assert got["frequency_hz"] == pytest.approx(mode.frequency_hz, rel=1e-9)

    for robot in ("parallel", "serial"):
        step = linear_step(PARAMS, robot=robot, spine_length_m=length)
        got = body["step"][robot]
        assert got["step_rad"] == pytest.approx(step.step_rad, rel=1e-12)
        assert got["endpoint_magnitude"] == pytest.approx(step.endpoint_magnitude, rel=1e-9)
        assert got["base_magnitude"] == pytest.approx(step.base_magnitude, rel=1e-9)
        k = 10
        index = int(np.argmin(np.abs(step.t_s - got["t_s"][k])))
        assert got["theta1e_rad"][k] == pytest.approx(step.theta1e_rad[index], rel=1e-9, abs=1e-12)

    power = power_effectiveness(PARAMS, x)
    assert body["power"]["link"] == pytest.approx(power.link, rel=1e-9)
    assert body["power"]["cable"] == pytest.approx(power.cable, rel=1e-9)
    assert body["power"]["axes"]["values"] == pytest.approx(power.axes.values.tolist(), rel=1e-9)
    compliance = relative_compliance(PARAMS, x)
    assert body["compliance"]["directional"] == pytest.approx(compliance.directional, rel=1e-9)

    # The cross-sections: along i_R (the first point) and i_β (a quarter of the way round).
    lc, frame = lc_matrix(PARAMS, x), spine_frame(x)
    quarter = (SECTION_POINTS - 1) // 4
    radial, beta = frame["radial"], frame["beta"]
    assert body["power"]["link_section"][0] == pytest.approx(
        [1.0 / math.sqrt(radial @ lc @ radial), 0.0], abs=1e-9
    )
    assert body["power"]["link_section"][quarter] == pytest.approx(
        [0.0, 1.0 / math.sqrt(beta @ lc @ beta)], abs=1e-9
    )
    assert power.link["+beta"] == pytest.approx(1.0 / math.sqrt(beta @ lc @ beta))
    # the compliance ellipsoid {LC u : |u| = 1} (semi-axes: the eigenvalues), cut by the plane
    inverse_square = np.linalg.inv(lc @ lc)
    assert body["compliance"]["section"][quarter] == pytest.approx(
        [0.0, 1.0 / math.sqrt(beta @ inverse_square @ beta)], abs=1e-9
    )
    radii = [math.hypot(*p) for p in body["compliance"]["section"]]
    values = compliance.axes.values
    assert values[0] * (1 - 1e-9) <= min(radii) <= max(radii) <= values[-1] * (1 + 1e-9)
    u = np.array([0.3, -0.2, 0.9]) / np.linalg.norm([0.3, -0.2, 0.9])
    deflection = lc @ u  # a unit force's relative deflection is on the ellipsoid
    assert deflection @ inverse_square @ deflection == pytest.approx(1.0)
    assert body["power"]["link_section"][0] == pytest.approx(body["power"]["link_section"][-1])

    statics = body["statics"]
    lengths = np.array(statics["spine_length_m"])
    angles = np.array([c["spine_angle_rad"] for c in statics["curves"]])
    assert angles[-1] == pytest.approx(PARAMS.geometry.spine_angle_max_rad)
    direct = statics_map(PARAMS, LoadCase(), spine_length_m=lengths, spine_angle_rad=angles)
    for j, curve in enumerate(statics["curves"]):
        assert curve["min_spine_force_n"] == pytest.approx(
            direct.min_spine_force_n[:, j].tolist(), rel=1e-9
        )
        margin = np.array(curve["spine_force_n"]) - np.array(curve["min_spine_force_n"])
        assert curve["spine_force_margin_n"] == pytest.approx(margin.tolist(), abs=1e-9)
        # the passive spine: the 25 lbf accumulator, within its 4% change over the stroke
        for force in curve["spine_force_n"]:
            assert force == pytest.approx(PARAMS.spine.passive_force_n, rel=0.05)
    assert statics["slack_anywhere"] is False  # thesis ch 4 item 4: 25 lbf holds, unloaded


def test_a_second_request_is_a_cache_hit_with_the_same_version(api: httpx.Client) -> None:
    first = _analysis(api)
    began = time.perf_counter()
    second = _analysis(api)
    warm_s = time.perf_counter() - began
    assert second["cached"] == {"modes": True, "step": True, "statics": True}
    assert second["config_version"] == first["config_version"]
    assert second["modes"] == first["modes"]
    assert second["statics"]["computed_at_unix_s"] == first["statics"]["computed_at_unix_s"]
    assert warm_s < 0.5


def test_a_heavier_load_lowers_the_first_mode_and_changes_the_version(api: httpx.Client) -> None:
    empty = _analysis(api)
    assert api.patch("/api/config", json={"load_kg": 0.9}).status_code == 200
    loaded = _analysis(api)
    assert loaded["config_version"] != empty["config_version"]
    assert loaded["cached"]["modes"] is False
    assert loaded["modes"]["load_kg"] == 0.9
    assert (
        loaded["modes"]["parallel"][0]["frequency_hz"]
        < empty["modes"]["parallel"][0]["frequency_hz"]
    )
    assert (
        loaded["modes"]["serial"][0]["frequency_hz"] < empty["modes"]["serial"][0]["frequency_hz"]
    )
    worst = loaded["statics"]["worst_margin_n"]
    assert worst < empty["statics"]["worst_margin_n"]  # the load needs more spine force
    assert api.patch("/api/config", json={"load_kg": 0.0}).status_code == 200
    again = _analysis(api)
    assert again["config_version"] == empty["config_version"]
    assert again["cached"]["modes"] is True  # the unloaded configuration is still cached


def test_active_spine_setting_moves_the_statics_margin(api: httpx.Client) -> None:
    reply = api.patch("/api/config", json={"spine_mode": "active", "spine_force_n": 40.0})
    assert reply.status_code == 200
    statics = _analysis(api)["statics"]
    assert statics["spine_mode"] == "active"
    for curve in statics["curves"]:
        assert curve["spine_force_n"] == pytest.approx([40.0] * len(curve["spine_force_n"]))
        assert curve["slack"] == [m < 0.0 for m in curve["spine_force_margin_n"]]
    assert statics["slack_anywhere"] is True  # 40 N is short of the minimum somewhere


def test_the_token_is_required(console: RunningConsole) -> None:
    with console.client(token=None) as anonymous:
        assert anonymous.get("/api/analysis").status_code == 401
    with console.client(token="wrong") as wrong:
        assert wrong.get("/api/analysis").status_code == 401
    with console.client(token=None) as by_query:
        assert by_query.get("/api/analysis", params={"token": TOKEN}).status_code == 200
    with console.client() as api:
        refused = api.get("/api/analysis", headers={"Origin": "http://evil.example"})
        assert refused.status_code == 403


def test_no_live_endpoint_is_a_503_that_says_why(monkeypatch: pytest.MonkeyPatch) -> None:
    """A console whose robot never answers has no current endpoint to analyse."""
    monkeypatch.setattr(server.app, "ROBOT_CONNECT_TIMEOUT_S", 0.3)
    with running_console(robot="tcp://127.0.0.1:9") as silent, silent.client() as api:
        reply = api.get("/api/analysis")
    assert reply.status_code == 503
    assert reply.json() == {"detail": "the robot is not connected: there is no current endpoint"}
