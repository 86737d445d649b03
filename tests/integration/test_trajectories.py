"""Trajectory upload, validation and runs on a real console (uvicorn on loopback)."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from typing import Any

import httpx
import numpy as np
import pytest

from sim.units import foot, inch
from tests.integration.console_server import RunningConsole

CENTER = [0.0, 0.0, inch(55.0)]


@pytest.fixture
def api(console: RunningConsole) -> Iterator[httpx.Client]:
    with console.client() as client:
        yield client
        client.post("/api/motion/stop")
        state = client.get("/api/state").json()
        if state["estop"]:
            client.post("/api/estop/reset")


def _upload(api: httpx.Client, spec: dict[str, Any]) -> httpx.Response:
    return api.post("/api/trajectories", json=spec)


def _track(api: httpx.Client, trajectory_id: str, timeout_s: float) -> list[dict[str, Any]]:
    """Sample the state until the run is over; the samples taken while it ran."""
    samples = []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        state = api.get("/api/state").json()
        if state["trajectory_id"] == trajectory_id:
            samples.append(state)
        elif samples:
            break
        time.sleep(0.02)
    return samples


def test_a_circle_validates_runs_and_tracks(api: httpx.Client) -> None:
    """The chapter 7 circle (27 in, here at .25 Hz to keep the test short): feasible, runs,
    reports progress, and the endpoint traces it within 2 cm (ch 7: within .5 in slow)."""
    spec = {
        "kind": "circle",
        "name": "ch7",
        "center_m": CENTER,
        "radius_m": inch(13.5),
        "frequency_hz": 0.25,
        "revolutions": 1,
        "plane": "yz",
    }
    created = _upload(api, spec)
    assert created.status_code == 201
    body = created.json()
    assert body["duration_s"] == pytest.approx(4.0)
    report = body["report"]
    assert report["feasible"] is True
    assert report["violations"] == []
    assert 0.0 < report["min_tension_n"] < report["peak_tension_n"]
    assert report["peak_speed_m_s"] == pytest.approx(2 * math.pi * 0.25 * inch(13.5), rel=0.05)
    assert api.post(f"/api/trajectories/{body['id']}/run").status_code == 202
    samples = _track(api, body["id"], timeout_s=20.0)
    following = [s for s in samples if s["mode"] == "trajectory" and s["trajectory_progress"] > 0]
    assert following, "the run never started following its path"
    progress = [s["trajectory_progress"] for s in following]
    assert progress == sorted(progress)
    assert progress[-1] > 0.9
    radius = [
        math.hypot(s["endpoint_m"][1] - CENTER[1], s["endpoint_m"][2] - CENTER[2])
        for s in following
        if s["trajectory_progress"] > 0.25
    ]
    assert max(abs(r - inch(13.5)) for r in radius) < 0.02
    assert max(abs(s["endpoint_m"][0]) for s in following) < 0.02


def test_the_box_of_chapter_7_is_feasible_at_both_speeds(api: httpx.Client) -> None:
    for speed in (foot(0.8), foot(2.0)):
        spec = {
            "kind": "box",
            "center_m": CENTER,
            "size_m": [foot(4), foot(4), foot(2)],
            "speed_m_s": speed,
        }
        report = _upload(api, spec).json()["report"]
        assert report["feasible"], report["violations"]


def test_an_infeasible_upload_lists_its_violations_and_cannot_run(api: httpx.Client) -> None:
    spec = {
        "kind": "circle",
        "center_m": [0.0, 0.0, 1.9],
        "radius_m": 0.5,
        "frequency_hz": 0.1,
        "revolutions": 1,
        "plane": "yz",
    }
    created = _upload(api, spec)
    assert created.status_code == 201
    report = created.json()["report"]
    assert report["feasible"] is False
    kinds = {v["kind"] for v in report["violations"]}
    assert "spine_too_long" in kinds
    assert all(0.0 <= v["t_s"] <= 10.0 and v["detail"] for v in report["violations"])
    before = api.get("/api/state").json()["setpoint_m"]
    refused = api.post(f"/api/trajectories/{created.json()['id']}/run")
    assert refused.status_code == 409
    assert refused.json()["detail"]["violations"]
    time.sleep(0.2)
    assert api.get("/api/state").json()["setpoint_m"] == pytest.approx(before)


def test_csv_upload_and_stop(api: httpx.Client) -> None:
    rows = ["t_s,x_m,y_m,z_m"] + [
        f"{t:.2f},{0.2 * math.sin(t):.5f},0.0,{inch(55):.5f}" for t in np.arange(0.0, 6.0, 0.5)
    ]
    created = api.post(
        "/api/trajectories",
        params={"name": "sine"},
        content="\n".join(rows),
        headers={"content-type": "text/csv"},
    )
    assert created.status_code == 201
    body = created.json()
    assert body["name"] == "sine"
    assert body["report"]["feasible"] is True
    assert api.post(f"/api/trajectories/{body['id']}/run").status_code == 202
    time.sleep(1.5)
    assert api.put("/api/setpoint", json={"position_m": CENTER}).status_code == 409  # running
    assert api.post("/api/motion/stop").status_code == 202
    time.sleep(0.5)
    stopped = api.get("/api/state").json()
    assert stopped["trajectory_id"] is None
    assert api.put("/api/setpoint", json={"position_m": CENTER}).status_code == 200


def test_estop_refuses_a_run(api: httpx.Client) -> None:
    spec = {
        "kind": "waypoints",
        "points": [
            {"t_s": 0.0, "position_m": CENTER},
            {"t_s": 2.0, "position_m": [0.1, 0.0, inch(55.0)]},
        ],
    }
    created = _upload(api, spec).json()
    api.post("/api/estop")
    refused = api.post(f"/api/trajectories/{created['id']}/run")
    assert refused.status_code == 409
    assert refused.json()["detail"]["reason"] == "estopped"


def test_list_get_delete(api: httpx.Client) -> None:
    spec = {
        "kind": "waypoints",
        "name": "wp",
        "interpolation": "smooth",
        "points": [
            {"t_s": 0.0, "position_m": CENTER},
            {"t_s": 1.0, "position_m": [0.05, 0.0, inch(55.0)]},
        ],
    }
    created = _upload(api, spec).json()
    listed = api.get("/api/trajectories").json()
    assert created["id"] in {t["id"] for t in listed}
    one = api.get(f"/api/trajectories/{created['id']}").json()
    assert one["kind"] == "waypoints"
    assert len(one["t_s"]) == len(one["position_m"]) > 2
    assert api.delete(f"/api/trajectories/{created['id']}").status_code == 204
    assert api.get(f"/api/trajectories/{created['id']}").status_code == 404
    assert api.delete(f"/api/trajectories/{created['id']}").status_code == 404


@pytest.mark.parametrize(
    ("body", "content_type", "message"),
    [
        ('{"kind": "spiral"}', "application/json", "union_tag_invalid"),
        (
            '{"kind": "circle", "center_m": [0, 0], "radius_m": 0.1, "frequency_hz": 0.1}',
            "application/json",
            "too_short",
        ),
        (
            '{"kind": "circle", "center_m": [0, 0, 1.5], "radius_m": -1, "frequency_hz": 0.1}',
            "application/json",
            "greater_than",
        ),
        (
            '{"kind": "waypoints", "points": [{"t_s": 1, "position_m": [0, 0, 1.5]},'
            ' {"t_s": 1, "position_m": [0, 0, 1.6]}]}',
            "application/json",
            "t_s must increase",
        ),
        ("t_s,x_m,y_m\n0,0,0\n", "text/csv", "header must be"),
        ("t_s,x_m,y_m,z_m\n0,0,0,1.5\n1,0,0,abc\n", "text/csv", "line 3"),
        ("t_s,x_m,y_m,z_m\n0,0,0,1.5\n", "text/csv", "at least two rows"),
        ("not json", "application/json", "json_invalid"),
    ],
)
def test_malformed_uploads_get_422(
    api: httpx.Client, body: str, content_type: str, message: str
) -> None:
    count = len(api.get("/api/trajectories").json())
    reply = api.post("/api/trajectories", content=body, headers={"content-type": content_type})
    assert reply.status_code == 422
    assert message in str(reply.json()["detail"])
    assert len(api.get("/api/trajectories").json()) == count  # nothing stored


def test_unknown_content_type_is_415(api: httpx.Client) -> None:
    reply = api.post("/api/trajectories", content="x", headers={"content-type": "text/plain"})
    assert reply.status_code == 415


def test_a_box_runs_and_tracks_its_edges(api: httpx.Client) -> None:
    """A smaller box than chapter 7's (to keep the test short) at .3 m/s: it runs and the
    endpoint stays within 3 cm of the path (ch 7: the fast unloaded box tracked within 1 in)."""
    size = [0.2, 0.2, 0.1]
    spec = {"kind": "box", "center_m": CENTER, "size_m": size, "speed_m_s": 0.3}
    body = _upload(api, spec).json()
    assert body["report"]["feasible"], body["report"]["violations"]
    path = np.array(api.get(f"/api/trajectories/{body['id']}").json()["position_m"])
    assert api.post(f"/api/trajectories/{body['id']}/run").status_code == 202
    samples = _track(api, body["id"], timeout_s=30.0)
    following = [s for s in samples if (s["trajectory_progress"] or 0) > 0.05]
    assert following
    assert following[-1]["trajectory_progress"] > 0.9
    for sample in following:
        gap = np.min(np.linalg.norm(path - np.asarray(sample["endpoint_m"]), axis=1))
        assert gap < 0.03


def test_pause_holds_the_path_and_resume_goes_on(api: httpx.Client) -> None:
    spec = {
        "kind": "circle",
        "center_m": CENTER,
        "radius_m": 0.1,
        "frequency_hz": 0.25,
        "revolutions": 1,
        "plane": "yz",
    }
    body = _upload(api, spec).json()
    assert api.post("/api/motion/pause").status_code == 409  # nothing runs yet
    api.post(f"/api/trajectories/{body['id']}/run")
    _wait = time.monotonic() + 10.0
    while (api.get("/api/state").json()["trajectory_progress"] or 0) < 0.3:
        assert time.monotonic() < _wait
        time.sleep(0.05)
    assert api.post("/api/motion/pause").status_code == 202
    time.sleep(0.6)
    paused = api.get("/api/state").json()
    assert paused["trajectory_paused"] is True
    time.sleep(0.5)
    still = api.get("/api/state").json()
    assert still["setpoint_m"] == pytest.approx(paused["setpoint_m"], abs=1e-9)  # at rest
    assert still["trajectory_progress"] == pytest.approx(paused["trajectory_progress"])
    assert api.post("/api/motion/resume").status_code == 202
    assert api.post("/api/motion/resume").status_code == 409  # not paused any more
    samples = _track(api, body["id"], timeout_s=15.0)
    assert samples[-1]["trajectory_progress"] > 0.9
    assert max(s["trajectory_progress"] for s in samples) > paused["trajectory_progress"]
