"""The parameter model refuses impossible values with messages that name the field and range."""

from __future__ import annotations

import dataclasses
import math

import pytest

from sim.params import Geometry, ParameterError, RobotParams, parameter_keys, with_overrides
from sim.presets import preset


def test_parameters_are_frozen(params: RobotParams) -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.geometry.base_radius_m = 1.0  # type: ignore[misc]


def test_override_replaces_one_field_and_leaves_the_original(params: RobotParams) -> None:
    changed = with_overrides(params, {"geometry.base_radius_m": 0.5, "name": "wide"})
    assert changed.geometry.base_radius_m == 0.5
    assert changed.name == "wide"
    assert changed.masses == params.masses
    assert params.geometry.base_radius_m == pytest.approx(0.3048)


def test_integers_are_accepted_as_floats(params: RobotParams) -> None:
    changed = with_overrides(params, {"masses.design_load_kg": 2})
    assert isinstance(changed.masses.design_load_kg, float)


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        (
            "geometry.base_radius_m",
            -1.0,
            "geometry.base_radius_m = -1 is out of range: accepted value > 0 m",
        ),
        (
            "geometry.base_radius_m",
            0.0,
            "geometry.base_radius_m = 0 is out of range: accepted value > 0 m",
        ),
        (
            "masses.rod_mass_kg",
            -0.1,
            "masses.rod_mass_kg = -0.1 is out of range: accepted value ≥ 0 kg",
        ),
        (
            "geometry.spine_angle_max_rad",
            math.pi / 2,
            "geometry.spine_angle_max_rad = 1.5708 is out of range: "
            "accepted 0 < value < 1.5708 rad (0° to 90°)",
        ),
        ("environment.gravity_m_s2", math.nan, "environment.gravity_m_s2 = nan is out of range"),
        (
            "masses.counterweight_mass_kg",
            "heavy",
            "masses.counterweight_mass_kg = 'heavy' is not a number",
        ),
        (
            "masses.counterweight_mass_kg",
            True,
            "masses.counterweight_mass_kg = True is not a number",
        ),
    ],
)
def test_impossible_values_are_refused_with_field_and_range(
    params: RobotParams, key: str, value: object, message: str
) -> None:
    with pytest.raises(ParameterError) as excinfo:
        with_overrides(params, {key: value})
    assert str(excinfo.value).startswith(message)


def test_unknown_key_names_the_known_ones(params: RobotParams) -> None:
    with pytest.raises(ParameterError) as excinfo:
        with_overrides(params, {"geometry.base_radus_m": 0.3})
    assert str(excinfo.value) == (
        "unknown parameter 'geometry.base_radus_m': geometry has base_radius_m, "
        "spine_length_min_m, spine_length_max_m, spine_angle_max_rad, cable_capacity_m, "
        "cable_length_max_m"
    )
    with pytest.raises(ParameterError, match=r"unknown parameter 'motor.kt'"):
        with_overrides(params, {"motor.kt": 1.0})


def test_cross_field_checks(params: RobotParams) -> None:
    with pytest.raises(ParameterError, match=r"spine_length_min_m = 2.5 must be below"):
        with_overrides(params, {"geometry.spine_length_min_m": 2.5})
    with pytest.raises(ParameterError, match="cable_capacity_m = 5 exceeds"):
        with_overrides(params, {"geometry.cable_capacity_m": 5.0})


def test_a_failing_override_changes_nothing(params: RobotParams) -> None:
    before = dataclasses.replace(params)
    with pytest.raises(ParameterError):
        with_overrides(params, {"geometry.base_radius_m": 0.4, "masses.rod_mass_kg": -1.0})
    assert params == before


def test_every_key_is_overridable(params: RobotParams) -> None:
    keys = parameter_keys()
    assert "geometry.base_radius_m" in keys
    assert "environment.gravity_m_s2" in keys
    for key in keys:
        section, name = key.split(".")
        value = getattr(getattr(params, section), name)
        assert getattr(getattr(with_overrides(params, {key: value}), section), name) == value


def test_unknown_preset_is_refused() -> None:
    with pytest.raises(ParameterError, match="unknown preset 'puma': available thesis"):
        preset("puma")


def test_geometry_cannot_be_built_invalid() -> None:
    with pytest.raises(ParameterError, match=r"geometry.base_radius_m"):
        Geometry(
            base_radius_m=-1.0,
            spine_length_min_m=1.0,
            spine_length_max_m=2.0,
            spine_angle_max_rad=1.0,
            cable_capacity_m=1.0,
            cable_length_max_m=2.0,
        )
