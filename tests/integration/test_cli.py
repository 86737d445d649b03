"""The ``spar analyze`` command line, run as a real process: its JSON contract and error paths."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

SPAR = str(Path(sys.executable).with_name("spar"))


def spar(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([SPAR, *args], capture_output=True, text=True, timeout=60, check=False)


def spar_json(*args: str) -> Any:
    done = spar(*args, "--json")
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


JOINT_KEYS = {"spine_length_m", "theta1_rad", "theta2_rad", "spine_angle_rad", "base_angle_rad"}


def test_kinematics_from_an_endpoint() -> None:
    doc = spar_json("analyze", "kinematics", "--endpoint", "0.3", "-0.2", "1.5")
    assert set(doc) >= {"joint", "cable_lengths_m", "in_workspace", "reason"}
    assert set(doc["joint"]) == JOINT_KEYS
    assert doc["joint"]["spine_length_m"] == pytest.approx(math.sqrt(0.09 + 0.04 + 2.25))
    assert len(doc["cable_lengths_m"]) == 3
    assert doc["in_workspace"] is True
    assert doc["reason"] is None


def test_the_three_entry_points_print_the_same_document() -> None:
    from_endpoint = spar_json("analyze", "kinematics", "--endpoint", "0.3", "-0.2", "1.5")
    joint = from_endpoint["joint"]
    from_joint = spar_json(
        "analyze",
        "kinematics",
        "--joint",
        *(repr(joint[k]) for k in ("spine_length_m", "theta1_rad", "theta2_rad")),
    )
    from_cables = spar_json(
        "analyze", "kinematics", "--cables", *(repr(v) for v in from_endpoint["cable_lengths_m"])
    )
    for doc in (from_joint, from_cables):
        assert doc.keys() == from_endpoint.keys()
        for key in JOINT_KEYS:
            assert doc["joint"][key] == pytest.approx(from_endpoint["joint"][key], abs=1e-9)
        assert doc["cable_lengths_m"] == pytest.approx(from_endpoint["cable_lengths_m"], abs=1e-9)
        assert doc["in_workspace"] == from_endpoint["in_workspace"]


def test_kinematics_reports_why_a_point_is_outside() -> None:
    doc = spar_json("analyze", "kinematics", "--endpoint", "0", "0", "2.5")
    assert doc["in_workspace"] is False
    assert doc["reason"] == "spine_too_long"
    doc = spar_json("analyze", "kinematics", "--endpoint", "1.7", "0", "0.9")
    assert doc["reason"] == "angle_over_limit"


def test_statics_contract_and_minimum_spine_force() -> None:
    doc = spar_json("analyze", "statics", "--endpoint", "0.8", "0.3", "1.6", "--load-kg", "0.45")
    assert set(doc) == {
        "cable_tension_n",
        "min_spine_force_n",
        "max_load_n",
        "taut",
        "spine_force_n",
    }
    assert doc["spine_force_n"] == pytest.approx(doc["min_spine_force_n"])
    assert doc["taut"] is True
    assert min(doc["cable_tension_n"]) == pytest.approx(0.0, abs=1e-9)


def test_statics_with_a_weak_spine_is_not_taut() -> None:
    doc = spar_json(
        "analyze",
        "statics",
        "--endpoint",
        "1.2",
        "0",
        "1.2",
        "--spine-force-n",
        "5",
        "--load-kg",
        "1",
    )
    assert doc["taut"] is False
    assert doc["spine_force_n"] == 5.0


def test_statics_switches_and_environment_force() -> None:
    base = ("analyze", "statics", "--endpoint", "0", "0", "1.5", "--spine-force-n", "60")
    weightless = spar_json(*base, "--no-gravity")
    assert weightless["min_spine_force_n"] == 0.0
    # an upward pull by the environment on a weightless vertical spine never slackens a cable
    pulled = spar_json(*base, "--no-gravity", "--force-n", "0", "0", "3")
    assert pulled["max_load_n"] is None  # unbounded
    no_cb = spar_json(*base, "--no-counterbalance")
    assert no_cb["cable_tension_n"] == pytest.approx(spar_json(*base)["cable_tension_n"])


def test_workspace_grid_and_plot(tmp_path: Path) -> None:
    plot = tmp_path / "ws.png"
    doc = spar_json(
        "analyze",
        "workspace",
        "--load-kg",
        "0.4536",
        "--spine-force-n",
        "111.2",
        "--lengths",
        "5",
        "--angles",
        "4",
        "--plot",
        str(plot),
    )
    assert len(doc["spine_length_m"]) == 5
    assert len(doc["spine_angle_rad"]) == 4
    assert len(doc["max_tension_n"]) == 5
    assert len(doc["max_tension_n"][0]) == 4
    assert len(doc["min_spine_force_n"]) == 5
    assert doc["taut"][0][0] is True
    assert doc["taut"][-1][-1] is False
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_human_readable_tables() -> None:
    done = spar("analyze", "statics", "--endpoint", "0.3", "0.2", "1.5")
    assert done.returncode == 0
    assert "min spine force" in done.stdout
    assert "(eq 4.5)" in done.stdout
    done = spar("analyze", "workspace", "--lengths", "3", "--angles", "3")
    assert done.returncode == 0
    assert "max cable tension [N]" in done.stdout


def test_config_file_and_set_options(tmp_path: Path) -> None:
    config = tmp_path / "robot.toml"
    config.write_text("[geometry]\nspine_length_max_m = 3.0\n", encoding="utf-8")
    doc = spar_json("analyze", "kinematics", "--config", str(config), "--endpoint", "0", "0", "2.5")
    assert doc["in_workspace"] is True
    doc = spar_json(
        "analyze",
        "kinematics",
        "--config",
        str(config),
        "--set",
        "geometry.spine_length_max_m=2.2",
        "--endpoint",
        "0",
        "0",
        "2.5",
    )
    assert doc["reason"] == "spine_too_long"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            (
                "analyze",
                "kinematics",
                "--set",
                "geometry.base_radius_m=-1",
                "--endpoint",
                "0",
                "0",
                "1",
            ),
            "spar: error: geometry.base_radius_m = -1 is out of range: accepted value > 0 m",
        ),
        (
            (
                "analyze",
                "kinematics",
                "--set",
                "geometry.spine_angle_max_rad=1.6",
                "--endpoint",
                "0",
                "0",
                "1",
            ),
            "spar: error: geometry.spine_angle_max_rad = 1.6 is out of range: "
            "accepted 0 < value < 1.5708 rad (0° to 90°)",
        ),
        (
            ("analyze", "statics", "--set", "masses.rod_mass_kg=-3", "--endpoint", "0", "0", "1"),
            "spar: error: masses.rod_mass_kg = -3 is out of range: accepted value ≥ 0 kg",
        ),
        (
            ("analyze", "kinematics", "--set", "geometry.radius=1", "--endpoint", "0", "0", "1"),
            "spar: error: unknown parameter 'geometry.radius': geometry has base_radius_m",
        ),
        (
            ("analyze", "kinematics", "--cables", "0.1", "0.1", "3"),
            "spar: error: cable lengths do not meet at a point",
        ),
        (
            ("analyze", "kinematics", "--endpoint", "0", "0", "0"),
            "spar: error: the endpoint cannot be at the pivot",
        ),
        (
            ("analyze", "statics", "--endpoint", "0", "0", "-1"),
            "spar: error: --endpoint z = -1: the endpoint must be above the base plane",
        ),
        (
            ("analyze", "statics", "--endpoint", "0", "0", "1", "--load-kg", "-1"),
            "spar: error: --load-kg -1",
        ),
        (
            ("analyze", "kinematics", "--config", "/nonexistent.toml", "--endpoint", "0", "0", "1"),
            "spar: error: cannot read config",
        ),
        (
            ("analyze", "kinematics", "--endpoint", "0", "0"),
            "spar analyze kinematics: error: argument --endpoint",
        ),
        (("analyze", "nonsense"), "spar analyze: error: argument topic: invalid choice"),
        (
            ("serve", "--host", "0.0.0.0"),
            "spar: error: --host 0.0.0.0: binding a non-loopback address needs an explicit --token",
        ),
        (
            ("serve", "--robot", "udp://h:1"),
            "spar: error: --robot 'udp://h:1': accepted 'sim'",
        ),
    ],
)
def test_errors_are_one_line_and_exit_2(args: tuple[str, ...], message: str) -> None:
    done = spar(*args)
    assert done.returncode == 2
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(message)
