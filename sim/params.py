"""The frozen, validated parameter model of a robot, and user overrides of it.

A :class:`RobotParams` holds everything about a robot that does not change while it runs —
geometry, masses, environment, drives, friction, controls, spine and structure — in sections.
Every field is a plain float in SI units with the unit in its name, and carries its accepted
range in its metadata; construction refuses a value outside that range (or NaN) with a
:class:`ParameterError` that names the field and the range. Presets (``sim.presets``) build
these objects with each constant's source beside it; users override fields by dotted key
(``geometry.base_radius_m``) through :func:`with_overrides`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

__all__ = [
    "Amplifier",
    "CableControl",
    "Environment",
    "Friction",
    "Geometry",
    "Motor",
    "ParameterError",
    "RobotParams",
    "Spine",
    "SpineMasses",
    "Structure",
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
class Motor:
    """One winch drive: DC gearmotor, gearbox and drum (chapter 5, Appendices 5.1 and 6.1).

    Forces and masses are reflected to the drum surface, as chapter 6 does: the drive's force on
    its cable is ``torque_constant · gear_ratio · current / winch_radius`` (the gearbox losses
    are in the measured friction of :class:`Friction`; the efficiency enters the power figures
    of chapter 8).
    """

    torque_constant_n_m_a: float = _param(unit="N·m/A", gt=0.0)
    back_emf_v_s_rad: float = _param(unit="V·s/rad", gt=0.0)
    resistance_ohm: float = _param(unit="Ω", gt=0.0)
    """Terminal resistance at the ambient temperature."""
    gear_ratio: float = _param(unit="", gt=0.0)
    gear_efficiency: float = _param(unit="", gt=0.0, le=1.0)
    winch_radius_m: float = _param(unit="m", gt=0.0)
    drum_mass_kg: float = _param(unit="kg", gt=0.0)
    """Motor, gearbox and drum inertia reflected to the drum surface (Mmotor)."""
    viscous_damping_n_s_m: float = _param(unit="N·s/m", ge=0.0)
    """Equivalent viscous damping at the drum surface (Beq)."""
    thermal_resistance_c_w: float = _param(unit="°C/W", gt=0.0)
    thermal_time_constant_s: float = _param(unit="s", gt=0.0)
    winding_temp_max_c: float = _param(unit="°C", gt=0.0)
    winding_temp_fault_margin_c: float = _param(unit="°C", ge=0.0)
    """The thermal fault trips this far below the maximum winding temperature."""
    ambient_temp_c: float = _param(unit="°C", ge=-50.0, le=100.0)
    copper_temp_coefficient_1_c: float = _param(unit="1/°C", ge=0.0)

    def __post_init__(self) -> None:
        _validate_fields(self, "motor")
        if self.ambient_temp_c >= self.winding_temp_max_c - self.winding_temp_fault_margin_c:
            raise ParameterError(
                "motor.ambient_temp_c must be below the fault temperature "
                "motor.winding_temp_max_c - motor.winding_temp_fault_margin_c"
            )

    @property
    def force_constant_n_a(self) -> float:
        """Drum-surface force per ampere, Kt·Gr/Rw, N/A."""
        return self.torque_constant_n_m_a * self.gear_ratio / self.winch_radius_m

    @property
    def continuous_current_a(self) -> float:
        """The current whose steady winding loss heats the winding to its maximum at stall,
        √((Tmax − Tamb)/(Rth·R)), A (Appendix 5.1 thermal constants)."""
        rise = self.winding_temp_max_c - self.ambient_temp_c
        hot = self.resistance_ohm * (1.0 + self.copper_temp_coefficient_1_c * rise)
        return math.sqrt(rise / (self.thermal_resistance_c_w * hot))


@dataclass(frozen=True, kw_only=True)
class Amplifier:
    """The current-mode servo amplifier (chapter 5 "Servo Amplifiers")."""

    transconductance_a_v: float = _param(unit="A/V", gt=0.0)
    supply_voltage_v: float = _param(unit="V", gt=0.0)
    peak_current_a: float = _param(unit="A", gt=0.0)
    """Current limit for short transients."""
    continuous_current_a: float = _param(unit="A", gt=0.0)
    """The limit the amplifier folds back to when the RMS current stays above it."""
    foldback_time_constant_s: float = _param(unit="s", gt=0.0)
    """Time constant of the RMS-current estimate that triggers the fold-back."""

    def __post_init__(self) -> None:
        _validate_fields(self, "amplifier")
        if self.continuous_current_a > self.peak_current_a:
            raise ParameterError(
                f"amplifier.continuous_current_a = {_num(self.continuous_current_a)} exceeds "
                f"amplifier.peak_current_a = {_num(self.peak_current_a)}"
            )


@dataclass(frozen=True, kw_only=True)
class Friction:
    """Coulomb friction with a static (breakaway) and a lower sliding level (Table 4.1)."""

    cable_static_n: float = _param(unit="N", ge=0.0)
    """Per winch drive, at the drum surface."""
    cable_sliding_n: float = _param(unit="N", ge=0.0)
    spine_static_n: float = _param(unit="N", ge=0.0)
    """Between rod and cylinder, along the spine."""
    spine_sliding_n: float = _param(unit="N", ge=0.0)
    stick_speed_m_s: float = _param(unit="m/s", gt=0.0)
    """Below this speed a surface that the applied force cannot break away stays stuck."""

    def __post_init__(self) -> None:
        _validate_fields(self, "friction")
        for part in ("cable", "spine"):
            if getattr(self, f"{part}_sliding_n") > getattr(self, f"{part}_static_n"):
                raise ParameterError(
                    f"friction.{part}_sliding_n must not exceed friction.{part}_static_n"
                )


@dataclass(frozen=True, kw_only=True)
class CableControl:
    """The three analog cable-length loops and the command prefilter (chapter 6, Appendix 6.1).

    Amplifier input u = K02·Klv·(L − Lref) + K03·Kv·L̇ (volts), current = Ksa·u: the position
    stiffness is K02·Klv·Ksa·Kf and the rate gain K03·Kv·Ksa·Kf (Kf: the motor's force
    constant). The proportional-only variant disconnects the tachometer.
    """

    position_amplifier_gain: float = _param(unit="V/V", gt=0.0)
    """K02, the amplifier's gain on the potentiometer error ("open loop gain")."""
    rate_amplifier_gain: float = _param(unit="V/V", ge=0.0)
    """K03, the amplifier's gain on the tachometer."""
    position_sensor_v_m: float = _param(unit="V/m", gt=0.0)
    """Klv, potentiometer volts per metre of cable."""
    tachometer_v_s_m: float = _param(unit="V·s/m", ge=0.0)
    """Kv, tachometer volts per metre per second of cable."""
    equivalent_mass_kg: float = _param(unit="kg", gt=0.0)
    """Meq, all inertia reflected to one drum surface, for the chapter 6 linear loop model."""
    prefilter_rad_s: float = _param(unit="rad/s", gt=0.0)
    """Corner of the single-pole filter on the endpoint command."""

    def __post_init__(self) -> None:
        _validate_fields(self, "control")


@dataclass(frozen=True, kw_only=True)
class Spine:
    """Passive (pneumatic) and active (electric cable-drive) spine (chapters 5–7)."""

    passive_force_n: float = _param(unit="N", ge=0.0)
    """Accumulator force at the reference extension."""
    passive_reference_extension_m: float = _param(unit="m", ge=0.0)
    passive_force_change: float = _param(unit="", ge=0.0, lt=1.0)
    """Fractional rise of the passive force from full extension to full retraction."""
    stroke_m: float = _param(unit="m", gt=0.0)
    active_force_max_n: float = _param(unit="N", gt=0.0)
    """The active spine's largest force reference."""
    active_drum_mass_kg: float = _param(unit="kg", gt=0.0)
    """Two gearmotors on one drum, reflected to the drum surface."""
    active_cable_stiffness_n_m: float = _param(unit="N/m", gt=0.0)
    """Spine drive cable with the load-cell mount, drum to rod base."""
    active_force_gain: float = _param(unit="A/N", gt=0.0)
    """Amplifier current per newton of load-cell force error."""
    active_tachometer_gain_a_s_m: float = _param(unit="A·s/m", ge=0.0)
    """Amplifier current per metre per second of spine drum speed (damping)."""
    min_force_margin_n: float = _param(unit="N", ge=0.0)
    """Added to the eq 4.5 minimum by the active spine's minimum-force reference."""

    def __post_init__(self) -> None:
        _validate_fields(self, "spine")


@dataclass(frozen=True, kw_only=True)
class Structure:
    """Flexibility of the cable drives and the rod (chapter 9, Appendices 9.2–9.3).

    Ka(R) and Kr(R) follow from these by the physics (see ``sim.flexible``): each cable drive is
    the cable's axial stiffness over its free length in series with the drive's own compliance;
    the rod is an overhung beam on the gland and piston, in series with the cylinder's bending.
    """

    rod_youngs_modulus_pa: float = _param(unit="Pa", gt=0.0)
    rod_diameter_m: float = _param(unit="m", gt=0.0)
    endpoint_rod_fraction: float = _param(unit="", ge=0.0, le=1.0)
    """Share of the rod's mass lumped at the endpoint (Appendix 9.2: 23%)."""
    cable_axial_stiffness_n: float = _param(unit="N", gt=0.0)
    """E·A of one cable."""
    cable_lead_m: float = _param(unit="m", ge=0.0)
    """Cable length between flag block and drum."""
    drive_stiffness_n_m: float = _param(unit="N/m", gt=0.0)
    """Flag block, drum and tracking-spring compliance of one drive, in series with the cable."""
    cylinder_bending_stiffness_n_m2: float = _param(unit="N·m²", gt=0.0)
    """E·I of the cylinder with its gimbal mount."""
    cable_damping_time_s: float = _param(unit="s", ge=0.0)
    """Ba = Ka · this (stiffness-proportional structural damping, eq 9.12)."""
    rod_damping_time_s: float = _param(unit="s", ge=0.0)
    """Br = Kr · this."""

    def __post_init__(self) -> None:
        _validate_fields(self, "structure")


@dataclass(frozen=True, kw_only=True)
class RobotParams:
    """All fixed parameters of one robot, by section."""

    name: str
    geometry: Geometry
    masses: SpineMasses
    environment: Environment
    motor: Motor
    amplifier: Amplifier
    friction: Friction
    control: CableControl
    spine: Spine
    structure: Structure


_SECTIONS: Final = (
    "geometry",
    "masses",
    "environment",
    "motor",
    "amplifier",
    "friction",
    "control",
    "spine",
    "structure",
)


def parameter_keys() -> list[str]:
    """Every dotted key that :func:`with_overrides` accepts, e.g. ``geometry.base_radius_m``."""
    return [
        f"{section}.{f.name}"
        for section in _SECTIONS
        for f in dataclasses.fields(_section_class(section))
    ]


def _section_class(name: str) -> type[Any]:
    classes: dict[str, type[Any]] = {
        "geometry": Geometry,
        "masses": SpineMasses,
        "environment": Environment,
        "motor": Motor,
        "amplifier": Amplifier,
        "friction": Friction,
        "control": CableControl,
        "spine": Spine,
        "structure": Structure,
    }
    return classes[name]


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
