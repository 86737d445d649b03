"""Loading parameters from a TOML file and --set options."""

from __future__ import annotations

from pathlib import Path

import pytest

from server.config_file import ConfigError, load_robot_config, load_robot_params, parse_set_option
from sim.params import ParameterError, RobotParams


def test_no_config_is_the_thesis_preset(params: RobotParams) -> None:
    assert load_robot_params() == params


def test_file_then_set_options_apply_in_order(tmp_path: Path) -> None:
    config = tmp_path / "robot.toml"
    config.write_text(
        'preset = "thesis"\nname = "long"\n\n[geometry]\nspine_length_max_m = 2.4\n'
        "base_radius_m = 0.35\n",
        encoding="utf-8",
    )
    params = load_robot_params(config, ["geometry.base_radius_m=0.4"])
    assert params.name == "long"
    assert params.geometry.spine_length_max_m == 2.4
    assert params.geometry.base_radius_m == 0.4


def test_the_config_keeps_its_preset_and_overrides(tmp_path: Path) -> None:
    """What ``spar report`` states: the preset, the file, and each override as given (a later
    ``--set`` of the same key wins)."""
    config = tmp_path / "robot.toml"
    config.write_text('name = "long"\n[geometry]\nbase_radius_m = 0.35\n', encoding="utf-8")
    loaded = load_robot_config(config, ["geometry.base_radius_m=0.4", "masses.design_load_kg=1"])
    assert loaded.preset_name == "thesis"
    assert loaded.config_path == config
    assert loaded.overrides == {
        "name": "long",
        "geometry.base_radius_m": 0.4,
        "masses.design_load_kg": 1,
    }
    assert loaded.params == load_robot_params(
        config, ["geometry.base_radius_m=0.4", "masses.design_load_kg=1"]
    )


def test_set_values_are_toml_literals() -> None:
    assert parse_set_option("geometry.base_radius_m=0.3") == ("geometry.base_radius_m", 0.3)
    assert parse_set_option("masses.design_load_kg = 1e-1") == ("masses.design_load_kg", 0.1)
    assert parse_set_option("name=bench") == ("name", "bench")


def test_malformed_set_option() -> None:
    with pytest.raises(ConfigError, match="expected KEY=VALUE"):
        parse_set_option("geometry.base_radius_m")


def test_missing_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"cannot read config .*missing.toml"):
        load_robot_params(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[geometry\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="is not valid TOML"):
        load_robot_params(bad)


def test_file_values_are_validated(tmp_path: Path) -> None:
    config = tmp_path / "robot.toml"
    config.write_text("[masses]\nrod_mass_kg = -2\n", encoding="utf-8")
    with pytest.raises(ParameterError, match=r"masses.rod_mass_kg = -2 is out of range"):
        load_robot_params(config)
    config.write_text("[geometry]\nbase_radius = 0.3\n", encoding="utf-8")
    with pytest.raises(ParameterError, match=r"unknown parameter 'geometry.base_radius'"):
        load_robot_params(config)
    config.write_text("[geometry.extra]\nx = 1\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"\[geometry.extra\] is not a parameter section"):
        load_robot_params(config)
