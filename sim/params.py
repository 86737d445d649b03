"""The frozen, validated parameter model of a robot, and user overrides of it.

A :class:`RobotParams` holds everything about a robot that does not change while it runs —
geometry, masses and the environment — grouped in sections. Every field is a plain float in SI
units with the unit in its name, and carries its accepted range in its metadata; construction
refuses a value outside that range (or NaN) with a :class:`ParameterError` that names the field
and the range. Presets (``sim.presets``) build these objects with each constant's source beside
it; users override fields by dotted key (``geometry.base_radius_m``) through
:func:`with_overrides`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

__all__ = [
    "Environment",
    "Geometry",
    "ParameterError",
    "RobotParams",
    "SpineMasses",
    "parameter_keys",
    "with_overrides",
]


class ParameterError(ValueError):
    """A parameter value or key that the model refuses; the message names the field."""


@dataclass(frozen=True)
class _Range:
    """The accepted range of one parameter, kept in the field's metadata."""

    unit: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def contains(self, value: float) -> bool:
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return not (
            self.high is not None and (value >= self.high if self.high_open else value > self.high)
        )

    def describe(self) -> str:
        """The range as a user reads it, e.g. ``0 < value < 1.5708 rad``."""
        parts = []
        if self.low is not None and self.high is not None:
            parts = [_num(self.low), "<" if self.low_open else "≤", "value"]
            parts += ["<" if self.high_open else "≤", _num(self.high)]
        elif self.low is not None:
            parts = ["value", ">" if self.low_open else "≥", _num(self.low)]
        elif self.high is not None:
            parts = ["value", "<" if self.high_open else "≤", _num(self.high)]
        text = " ".join(parts) if parts else "any finite value"
        if self.unit == "rad":
            extras = [f"{math.degrees(b):g}°" for b in (self.low, self.high) if b is not None]
            return f"{text} rad ({' to '.join(extras)})"
        return f"{text} {self.unit}"


def _num(value: float) -> str:
    return f"{value:.6g}"


_RANGE_KEY: Final = "spar_range"


def _param(
    *,
    unit: str,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
) -> Any:
    """A dataclass field for a float parameter with its unit and accepted range."""
    bound = _Range(
        unit=unit,
        low=gt if gt is not None else ge,
        high=lt if lt is not None else le,
        low_open=gt is not None,
        high_open=lt is not None,
    )
    return field(metadata={_RANGE_KEY: bound})


def _validate_fields(section: object, prefix: str) -> None:
    for f in dataclasses.fields(section):  # type: ignore[arg-type]
        bound = f.metadata.get(_RANGE_KEY)
        if bound is None:
            continue
        value = getattr(section, f.name)
        key = f"{prefix}.{f.name}"
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f"{key} = {value!r} is not a number: accepted {bound.describe()}")
        if not math.isfinite(value) or not bound.contains(float(value)):
            raise ParameterError(
                f"{key} = {_num(value)} is out of range: accepted {bound.describe()}"
            )
        object.__setattr__(section, f.name, float(value))


@dataclass(frozen=True, kw_only=True)
class Geometry:
    """Where the tie points are and how far the robot reaches (thesis fig 2.1, Appendix 3.1).

    The base frame has the gimbal pivot O at its origin and +z up; tie points I, II, III lie on
    the base plane z = 0 at radius ``base_radius_m`` and angles 0°, 240°, 120°, i.e. at
    (Rb, 0, 0), (−Rb/2, −√3/2 Rb, 0), (−Rb/2, +√3/2 Rb, 0).
    """

    base_radius_m: float = _param(unit="m", gt=0.0)
    """Rb, radius of the circle of cable tie points (flag blocks) on the base plane."""
    spine_length_min_m: float = _param(unit="m", gt=0.0)
    """Shortest spine length R (pivot to endpoint) the spine can take."""
    spine_length_max_m: float = _param(unit="m", gt=0.0)
    """Longest spine length R the spine can take."""
    spine_angle_max_rad: float = _param(unit="rad", gt=0.0, lt=math.pi / 2)
    """Largest spine angle β from the vertical."""
    cable_capacity_m: float = _param(unit="m", gt=0.0)
    """Length of cable one winch drum stores between fully wound and fully paid out."""
    cable_length_max_m: float = _param(unit="m", gt=0.0)
    """Tie point to endpoint cable length when the drum is fully paid out; fully wound it is
    ``cable_length_max_m - cable_capacity_m``."""

    def __post_init__(self) -> None:
        _validate_fields(self, "geometry")
        if self.spine_length_min_m >= self.spine_length_max_m:
            raise ParameterError(
                f"geometry.spine_length_min_m = {_num(self.spine_length_min_m)} must be below "
                f"geometry.spine_length_max_m = {_num(self.spine_length_max_m)}"
            )
        if self.cable_capacity_m > self.cable_length_max_m:
            raise ParameterError(
                f"geometry.cable_capacity_m = {_num(self.cable_capacity_m)} exceeds "
                f"geometry.cable_length_max_m = {_num(self.cable_length_max_m)}: "
                "a fully wound cable cannot be shorter than zero"
            )

    @property
    def cable_length_min_m(self) -> float:
        """Tie point to endpoint cable length with the drum fully wound, m."""
        return self.cable_length_max_m - self.cable_capacity_m


@dataclass(frozen=True, kw_only=True)
class SpineMasses:
    """The masses that load the statics (thesis chapters 4 and 5, Appendix 9.1).

    The spine is the cylinder (fixed in the gimbal, with the gimbal and counterweight lumped on
    it as in Appendix 9.1) and the rod that slides in it; the endpoint is
    ``rod_tip_to_endpoint_m`` beyond the rod tip. Distances along the spine axis are measured
    from the pivot O, positive toward the endpoint. Each part is a uniform slender body; the
    counterweight is a point mass below the pivot.
    """

    rod_mass_kg: float = _param(unit="kg", ge=0.0)
    """Mr, the sliding rod."""
    rod_length_m: float = _param(unit="m", gt=0.0)
    """Length of the rod."""
    rod_tip_to_endpoint_m: float = _param(unit="m", ge=0.0)
    """Distance from the rod tip to the cable tie point E (the endpoint fitting)."""
    cylinder_mass_kg: float = _param(unit="kg", ge=0.0)
    """Mp, the cylinder with the gimbal (the gimbal sits at the pivot)."""
    cylinder_length_m: float = _param(unit="m", gt=0.0)
    """Length of the cylinder body."""
    cylinder_pivot_offset_m: float = _param(unit="m", ge=0.0)
    """Distance of the pivot above the cylinder's lower end."""
    counterweight_mass_kg: float = _param(unit="kg", ge=0.0)
    """The counterbalance on the lower end of the cylinder."""
    counterweight_offset_m: float = _param(unit="m", ge=0.0)
    """Distance of the counterweight's centre below the pivot."""
    design_load_kg: float = _param(unit="kg", ge=0.0)
    """The design load carried at the endpoint in the "loaded" cases."""

    def __post_init__(self) -> None:
        _validate_fields(self, "masses")
        if self.cylinder_pivot_offset_m > self.cylinder_length_m:
            raise ParameterError(
                f"masses.cylinder_pivot_offset_m = {_num(self.cylinder_pivot_offset_m)} must not "
                f"exceed masses.cylinder_length_m = {_num(self.cylinder_length_m)}"
            )

    @property
    def cylinder_cg_m(self) -> float:
        """Lc1 of the cylinder alone: its centroid's distance above the pivot, m."""
        return 0.5 * self.cylinder_length_m - self.cylinder_pivot_offset_m

    def rod_cg_m(self, spine_length_m: float) -> float:
        """Lc2: the rod centroid's distance from the pivot at spine length R, m."""
        return spine_length_m - self.rod_tip_to_endpoint_m - 0.5 * self.rod_length_m


@dataclass(frozen=True, kw_only=True)
class Environment:
    """What surrounds the robot."""

    gravity_m_s2: float = _param(unit="m/s²", ge=0.0)
    """Magnitude of gravity along −z; 0 for the space case."""

    def __post_init__(self) -> None:
        _validate_fields(self, "environment")


@dataclass(frozen=True, kw_only=True)
class RobotParams:
    """All fixed parameters of one robot, by section."""

    name: str
    geometry: Geometry
    masses: SpineMasses
    environment: Environment


_SECTIONS: Final = ("geometry", "masses", "environment")


def parameter_keys() -> list[str]:
    """Every dotted key that :func:`with_overrides` accepts, e.g. ``geometry.base_radius_m``."""
    return [
        f"{section}.{f.name}"
        for section in _SECTIONS
        for f in dataclasses.fields(_section_class(section))
    ]


def _section_class(name: str) -> type[Any]:
    return {"geometry": Geometry, "masses": SpineMasses, "environment": Environment}[name]


def with_overrides(params: RobotParams, overrides: Mapping[str, object]) -> RobotParams:
    """Return ``params`` with fields replaced by dotted key; the input is left unchanged.

    ``overrides`` maps keys such as ``"geometry.base_radius_m"`` to numbers (the key ``"name"``
    renames the robot). All overrides are applied together and the result is validated as a
    whole, so either every override takes effect or a :class:`ParameterError` is raised and
    nothing does.
    """
    by_section: dict[str, dict[str, object]] = {}
    name = params.name
    for key, value in overrides.items():
        if key == "name":
            if not isinstance(value, str) or not value:
                raise ParameterError(f"name = {value!r} must be a non-empty string")
            name = value
            continue
        section, _, field_name = key.partition(".")
        if section not in _SECTIONS or not field_name:
            raise ParameterError(
                f"unknown parameter {key!r}: keys are 'name' or SECTION.FIELD with SECTION one "
                f"of {', '.join(_SECTIONS)}"
            )
        known = [f.name for f in dataclasses.fields(_section_class(section))]
        if field_name not in known:
            raise ParameterError(f"unknown parameter {key!r}: {section} has {', '.join(known)}")
        by_section.setdefault(section, {})[field_name] = value
    replaced = {
        section: dataclasses.replace(getattr(params, section), **changes)
        for section, changes in by_section.items()
    }
    return dataclasses.replace(params, name=name, **replaced)
