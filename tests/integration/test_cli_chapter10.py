"""``spar analyze serial-modes | chapter10`` as real processes: the JSON contracts, the plots
and the errors."""

from __future__ import annotations

from pathlib import Path

from tests.integration.test_cli import spar, spar_json

PNG = b"\x89PNG\r\n\x1a\n"


def test_serial_modes_contract(tmp_path: Path) -> None:
    plot = tmp_path / "serial.png"
    docs = spar_json("analyze", "serial-modes", "--plot", str(plot))
    assert [round(d["spine_length_m"], 4) for d in docs] == [1.524, 1.778, 2.032]
    for doc in docs:
        assert set(doc) == {
            "spine_length_m",
            "load_kg",
            "serial_hz",
            "serial_damping",
            "serial_shapes",
            "parallel_hz",
            "table_9_3_hz",
        }
        assert set(doc["serial_shapes"][0]) == {"theta_m", "R", "theta1", "theta1e"}
        assert doc["serial_hz"] == sorted(doc["serial_hz"])
    assert docs[1]["table_9_3_hz"] == [4.4, 8.5]  # Table 9.3 at 70 in
    assert plot.read_bytes().startswith(PNG)
    loaded = spar_json("analyze", "serial-modes", "--spine-length-m", "1.7", "--load-kg", "0.907")
    assert loaded[0]["table_9_3_hz"] is None  # no thesis row for 1.7 m, nor for a load
    assert loaded[0]["serial_hz"][0] < docs[1]["serial_hz"][0]


def test_chapter10_contract(tmp_path: Path) -> None:
    steps, responses = tmp_path / "c10.png", tmp_path / "c10f.png"
    doc = spar_json(
        "analyze", "chapter10", "--plot", str(steps), "--frequency-plot", str(responses)
    )
    assert set(doc) == {"spine_length_m", "steps", "sweeps", "frequency_responses"}
    assert [(s["robot"], s["load_kg"] > 0) for s in doc["steps"]] == [
        ("parallel", False),
        ("parallel", True),
        ("serial", False),
        ("serial", True),
    ]
    assert [s["parameter"] for s in doc["sweeps"]] == [
        "spine_length_m",
        "actuator_stiffness_scale",
        "rod_stiffness_scale",
    ]
    for sweep in doc["sweeps"]:
        for table in (sweep["endpoint_magnitude"], sweep["base_magnitude"]):
            assert set(table) == {
                "parallel_unloaded",
                "parallel_loaded",
                "serial_unloaded",
                "serial_loaded",
            }
            assert all(len(v) == len(sweep["values"]) for v in table.values())
    assert len(doc["frequency_responses"]) == 4
    assert steps.read_bytes().startswith(PNG)
    assert responses.read_bytes().startswith(PNG)


def test_serial_modes_refuses_a_spine_out_of_range() -> None:
    done = spar("analyze", "serial-modes", "--spine-length-m", "3.0")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1, done.stderr
    assert done.stderr.startswith("spar: error: --spine-length-m 3:")
