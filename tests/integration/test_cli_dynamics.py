"""``spar analyze modes | loop | step | power-saving`` and ``spar bench`` as real processes."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.integration.test_cli import spar, spar_json


def test_modes_contract() -> None:
    docs = spar_json("analyze", "modes", "--spine-length-m", "1.524", "1.778", "2.032")
    assert [d["spine_length_m"] for d in docs] == [1.524, 1.778, 2.032]
    for doc in docs:
        assert set(doc) >= {"spine_length_m", "parallel_hz", "parallel_shapes"}
        assert doc["parallel_hz"] == sorted(doc["parallel_hz"])
        assert len(doc["parallel_shapes"]) == len(doc["parallel_hz"])
        assert set(doc["parallel_shapes"][0]) == {
            "L1",
            "L2",
            "L3",
            "R",
            "theta1e",
            "theta2e",
            "theta1",
            "theta2",
        }
    loaded = spar_json("analyze", "modes", "--spine-length-m", "1.778", "--load-kg", "0.907")
    assert loaded[0]["parallel_hz"][0] < docs[1]["parallel_hz"][0]


def test_loop_contract() -> None:
    doc = spar_json("analyze", "loop")
    assert set(doc) == {"proportional", "pd"}
    assert set(doc["proportional"]) >= {"poles", "damping"}
    assert set(doc["pd"]) == {"crossover_rad_s", "phase_margin_deg", "closed_loop_poles"}
    assert all(len(pole) == 2 for pole in doc["pd"]["closed_loop_poles"])


def test_step_contract_and_plot(tmp_path: Path) -> None:
    plot = tmp_path / "step.png"
    doc = spar_json(
        "analyze",
        "step",
        "--axis",
        "x",
        "--spine-length-m",
        "1.778",
        "--duration-s",
        "0.6",
        "--plot",
        str(plot),
    )
    metrics = doc["metrics"]
    assert set(metrics) == {
        "rise_time_60_s",
        "cable_overshoot",
        "endpoint_magnitude",
        "base_magnitude",
        "spine_force_deviation",
        "current_limited",
    }
    assert 0.1 < metrics["rise_time_60_s"] < 0.3
    assert len(doc["series"]["t_s"]) == len(doc["series"]["theta1e_rad"]) == 300
    assert plot.read_bytes()[:4] == b"\x89PNG"
    active = spar_json(
        "analyze",
        "step",
        "--axis",
        "z",
        "--spine",
        "active",
        "--spine-force-n",
        "100",
        "--duration-s",
        "0.5",
    )
    assert active["spine"] == "active"
    assert active["metrics"]["spine_force_deviation"] > 0.0


def test_power_saving_contract() -> None:
    doc = spar_json("analyze", "power-saving", "--trajectory", "circle")
    (entry,) = doc["trajectories"]
    assert entry["name"] == "circle"
    assert entry["active_minimum"]["total_w"] < entry["passive"]["total_w"]
    assert doc["total"]["saving"] == pytest.approx(entry["saving"])


def test_bench_reports_the_realtime_factor() -> None:
    doc = spar_json("bench", "--seconds", "0.5")
    assert doc["sim_realtime_factor"] > 0.0
    assert doc["sim_realtime_factor_interpreted"] > 0.0
    assert doc["physics_step_s"] == 5e-4
    for transport in ("tcp", "pty"):  # spar emulate in its own process, one 2 ms tick away
        assert 0.0 < doc["link_round_trip_ms"][transport]["p50"] < 1000.0
        assert doc["link_frame_loss"][transport] == 0.0  # reliable transports, no injection


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("analyze", "modes", "--spine-length-m", "3.0"), "spar: error: --spine-length-m 3:"),
        (("analyze", "step", "--load-kg", "-1"), "spar: error: --load-kg -1: accepted 0 to 10 kg"),
        (
            ("analyze", "step", "--spine", "active", "--spine-force-n", "500"),
            "spar: error: spine_force_n = 500: accepted 0 ≤ value ≤ 155.688 N",
        ),
        (
            ("analyze", "power-saving", "--trajectory", "ellipse"),
            "spar: error: unknown trajectory 'ellipse': available circle",
        ),
        (("bench", "--seconds", "0"), "spar: error: --seconds: accepted 0.5 to 600"),
    ],
)
def test_dynamics_errors_are_one_line_and_exit_2(args: tuple[str, ...], message: str) -> None:
    done = spar(*args)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1, done.stderr
    assert done.stderr.startswith(message)
