"""The dashboard's Analysis view: the thesis analyses for the console's configuration as it is now.

``GET /api/analysis`` answers with :func:`analyze`: for the console's parameters, the robot's live
settings (load, spine mode and force, gravity, rate feedback, prefilter) and the latest endpoint,

- the closed-loop modes of the parallel robot and of its "dynamically equivalent" serial robot
  (chapter 9: ``sim.modes``, ``sim.serial``),
- chapter 10's step comparison of the two (``sim.chapter10.linear_step``),
- the power-effectiveness and relative-compliance ellipses at the endpoint, cut by the plane of
  i_R and i_β (chapter 8: ``sim.effectiveness``, ``sim.compliance``),
- the statics margins over the workspace: the eq 4.5 minimum spine force, the largest cable
  tension and the present spine force's margin over the minimum (chapter 4: ``sim.statics_map``).

The linear models of chapters 9 and 10 are at the vertical spine, so only the spine length of the
pose enters them; it is rounded to :data:`SPINE_LENGTH_STEP_M` so that a robot holding still (or
creeping) reuses one computation. Modes, steps and the statics map are cached by exactly what
determines each (:class:`AnalysisCache`); the ellipses and the margin at the pose are cheap and are
recomputed on every request. Everything here is a pure function of its inputs and runs in a
worker thread, never on the event loop or the robot loop.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Hashable, Sequence
from typing import Generic, Literal, TypeVar

import numpy as np
from pydantic import BaseModel, Field

from sim.chapter10 import LinearStep, linear_step
from sim.compliance import relative_compliance
from sim.drives import passive_spine_force
from sim.effectiveness import PrincipalAxes, lc_matrix, power_effectiveness, spine_frame
from sim.flexible import COORDINATES, cylinder_top_m
from sim.kinematics import FloatArray, endpoint_from_spherical, spine_angles
from sim.modes import Mode, parallel_modes
from sim.params import RobotParams, with_overrides
from sim.plant import plant_constants
from sim.robot import RobotSettings
from sim.serial import SERIAL_COORDINATES, serial_modes
from sim.statics import LoadCase, cable_tensions, min_spine_force
from sim.statics_map import BASE_ANGLE_SAMPLES, statics_map

__all__ = [
    "SECTION_POINTS",
    "SPINE_LENGTH_STEP_M",
    "STEP_POINTS_MAX",
    "AnalysisCache",
    "AnalysisResponse",
    "AnalysisUnavailableError",
    "analyze",
]

SPINE_LENGTH_STEP_M = 0.01
"""The spine length of the linear analyses is rounded to this (1 cm): the modes change by well
under 1% per centimetre, and a still robot then reuses one computation."""
STEP_POINTS_MAX = 400
"""Largest number of samples per step-response curve sent to the browser."""
SECTION_POINTS = 73
"""Points on each ellipse cross-section (every 5°, the first repeated at the end to close it)."""
STATICS_LENGTHS = 25
"""Spine lengths of the statics map, evenly from the shortest to the longest spine."""
STATICS_ANGLES = 5
"""Spine angles of the statics map, evenly from the vertical to the largest spine angle."""
CACHE_ENTRIES = 32
"""Entries each part of the cache keeps (least recently used dropped first)."""

MODEL_NOTE = (
    "Closed-loop linear models at the vertical spine (chapter 9: eq 9.13 for the parallel robot, "
    "Appendix 9.4 for the equivalent serial robot) at the present spine length, rounded to 1 cm "
    "and kept within the preset's range; the present spine and base angles do not enter them. "
    "Shapes are in the plane where θ1 swings, largest component 1 (m for L and R, rad for "
    "angles); spine_deflection is the spine's lateral displacement at shape_stations_m (pivot, "
    "cylinder top, endpoint), largest 1."
)
STEP_NOTE = (
    "Chapter 10's 1 in step on cable 1 (a spine-angle step of step_rad) through the command "
    "prefilter, on the same linear models at the vertical; the magnitudes are the first "
    "oscillation past the step over the step (endpoint: θ1e, base: θ1)."
)
POWER_NOTE = (
    "Chapter 8 in zero gravity at the present endpoint, dimensionless. Link case: 1/√(dᵀ LC d) "
    "(eq 8.7); cable case: the minimum-force active spine of eq 8.9, whatever the console's "
    "spine setting. Section points are (radial, beta) components of the ellipsoid's cut by the "
    "i_R–i_β plane."
)
COMPLIANCE_NOTE = (
    "Relative endpoint compliance (eq 8.17, a single cable's compliance = 1), dimensionless, at "
    "the present endpoint. The section is the cut of the compliance ellipsoid, the deflections "
    "Ka·δx = LC·u of unit forces u, whose semi-axes are LC's eigenvalues; the directional values "
    "dᵀ LC d (deflection along the force) touch it along the principal axes."
)
STATICS_NOTE = (
    "Worst case over the base angle at each spine length and angle (figs 4.2–4.6) for the "
    "present load and gravity setting: the eq 4.5 minimum spine force, the present spine force "
    "(passive: the accumulator's force at that length; active: the setting, or the minimum plus "
    "the margin when tracking it) and its margin over the minimum (negative: a cable goes "
    "slack), and the largest cable tension at the present spine force."
)


class AnalysisUnavailableError(Exception):
    """There is no usable endpoint to analyse (the reason is the message)."""


# ------------------------------------------------------------------------------ response models
Pair = tuple[float, float]


class PoseOut(BaseModel):
    endpoint_m: list[float] = Field(description="Latest telemetry endpoint, base frame, m")
    spine_length_m: float = Field(description="|endpoint|, m")
    spine_angle_rad: float = Field(description="β from the vertical, rad")
    base_angle_rad: float = Field(description="α in the XY plane (0 at the vertical), rad")
    analysis_spine_length_m: float = Field(
        description="Spine length of the linear models: rounded to 1 cm, within the preset's range"
    )
    min_spine_force_n: float = Field(description="Eq 4.5 minimum spine force at this pose, N")
    spine_force_n: float = Field(description="The present spine force at this pose, N")
    spine_force_margin_n: float = Field(description="spine_force_n − min_spine_force_n, N")


class ModeOut(BaseModel):
    frequency_hz: float
    damping_ratio: float
    shape: dict[str, float] = Field(description="Amplitude by coordinate, largest 1")
    spine_deflection: list[float] = Field(
        description="Lateral displacement at shape_stations_m, largest magnitude 1"
    )


class ModesOut(BaseModel):
    spine_length_m: float
    load_kg: float
    rate_feedback: bool
    model_note: str
    shape_stations_m: list[float] = Field(description="Pivot, cylinder top, endpoint; m")
    shape_units: dict[str, str]
    parallel: list[ModeOut]
    serial: list[ModeOut]
    computed_at_unix_s: float


class StepOut(BaseModel):
    robot: Literal["parallel", "serial"]
    step_rad: float
    endpoint_magnitude: float
    base_magnitude: float
    t_s: list[float]
    theta1_rad: list[float]
    theta1e_rad: list[float]


class StepsOut(BaseModel):
    spine_length_m: float
    load_kg: float
    prefilter_rad_s: float
    rate_feedback: bool
    model_note: str
    parallel: StepOut
    serial: StepOut
    computed_at_unix_s: float


class AxesOut(BaseModel):
    values: list[float] = Field(description="Eigenvalues of LC, ascending, dimensionless")
    vectors: list[list[float]] = Field(
        description="Unit eigenvectors, base frame: vectors[k] belongs to values[k]"
    )
    vectors_spine_frame: list[list[float]] = Field(
        description="The same eigenvectors as (radial, beta, alpha) components"
    )


class PowerOut(BaseModel):
    model_note: str
    link: dict[str, float] = Field(description="Link case by signed direction (eq 8.7)")
    cable: dict[str, float] = Field(description="Cable case by signed direction (eq 8.9)")
    spine_force_ratio: dict[str, float] = Field(description="R_f of eq 8.8 by signed direction")
    axes: AxesOut
    link_section: list[Pair] = Field(description="Link ellipsoid cut, (radial, beta) points")
    cable_points: dict[str, Pair] = Field(
        description="Cable case in ±radial and ±beta as (radial, beta) points"
    )


class ComplianceOut(BaseModel):
    model_note: str
    directional: dict[str, float] = Field(description="dᵀ LC d for radial, beta, alpha")
    axes: AxesOut
    section: list[Pair] = Field(
        description="Cut of the compliance ellipsoid (semi-axes: LC's eigenvalues), (radial, "
        "beta) points"
    )
    directional_points: dict[str, Pair] = Field(
        description="The directional values in ±radial and ±beta as (radial, beta) points"
    )


class StaticsCurve(BaseModel):
    spine_angle_rad: float
    min_spine_force_n: list[float]
    spine_force_n: list[float]
    spine_force_margin_n: list[float]
    max_tension_n: list[float]
    slack: list[bool] = Field(description="The margin is negative: a cable goes slack")


class StaticsOut(BaseModel):
    model_note: str
    load_kg: float
    gravity: bool
    spine_mode: Literal["passive", "active"]
    spine_reference: Literal["constant", "minimum"]
    spine_length_m: list[float]
    curves: list[StaticsCurve]
    worst_margin_n: float
    slack_anywhere: bool
    computed_at_unix_s: float


class AnalysisResponse(BaseModel):
    """The thesis analyses for the console's current configuration (SI units, rad)."""

    config_version: str = Field(
        description="Hash of everything the cached parts depend on (parameters, settings, "
        "rounded spine length): equal versions have equal modes, steps and statics"
    )
    computed_at_unix_s: float = Field(description="When this answer was put together")
    cached: dict[str, bool] = Field(description="modes, step, statics: taken from the cache")
    pose: PoseOut
    modes: ModesOut
    step: StepsOut
    power: PowerOut
    compliance: ComplianceOut
    statics: StaticsOut


# ------------------------------------------------------------------------------ the cache
_T = TypeVar("_T")


class _Lru(Generic[_T]):
    def __init__(self, capacity: int) -> None:
        self.capacity = capacity
        self.entries: OrderedDict[Hashable, _T] = OrderedDict()


class AnalysisCache:
    """Least-recently-used caches of the expensive parts, one per part, thread-safe.

    One lock covers lookups and computations, so two requests for the same configuration compute
    it once (the second waits and hits).
    """

    def __init__(self, capacity: int = CACHE_ENTRIES) -> None:
        self._lock = threading.Lock()
        self._modes: _Lru[ModesOut] = _Lru(capacity)
        self._steps: _Lru[StepsOut] = _Lru(capacity)
        self._statics: _Lru[StaticsOut] = _Lru(capacity)

    def _get(self, lru: _Lru[_T], key: Hashable, compute: Callable[[], _T]) -> tuple[_T, bool]:
        with self._lock:
            if key in lru.entries:
                lru.entries.move_to_end(key)
                return lru.entries[key], True
            value = compute()
            lru.entries[key] = value
            while len(lru.entries) > lru.capacity:
                lru.entries.popitem(last=False)
            return value, False

    def modes(self, key: Hashable, compute: Callable[[], ModesOut]) -> tuple[ModesOut, bool]:
        return self._get(self._modes, key, compute)

    def steps(self, key: Hashable, compute: Callable[[], StepsOut]) -> tuple[StepsOut, bool]:
        return self._get(self._steps, key, compute)

    def statics(self, key: Hashable, compute: Callable[[], StaticsOut]) -> tuple[StaticsOut, bool]:
        return self._get(self._statics, key, compute)


# ------------------------------------------------------------------------------ the analyses
def _endpoint(endpoint_m: object) -> FloatArray:
    """The telemetry endpoint as a checked (3,) array, or :class:`AnalysisUnavailableError`."""
    try:
        x = np.asarray(endpoint_m, dtype=float)
    except (TypeError, ValueError):
        x = np.full(1, np.nan)
    if x.shape != (3,) or not np.all(np.isfinite(x)):
        raise AnalysisUnavailableError(
            f"the latest telemetry has no usable endpoint_m (a finite 3-vector, m): {endpoint_m!r}"
        )
    if x[2] <= 0.0:
        raise AnalysisUnavailableError(
            f"the endpoint {x.round(4).tolist()} m is not above the base plane (z > 0): the "
            "chapter 8 analyses are singular there"
        )
    return x


def _analysis_spine_length(params: RobotParams, spine_length_m: float) -> float:
    g = params.geometry
    rounded = round(spine_length_m / SPINE_LENGTH_STEP_M) * SPINE_LENGTH_STEP_M
    return float(min(max(rounded, g.spine_length_min_m), g.spine_length_max_m))


def _mode_out(mode: Mode, stations: Sequence[float]) -> ModeOut:
    _, gland, tip = stations
    lateral = [0.0, gland * mode.shape["theta1"], tip * mode.shape["theta1e"]]
    biggest = max(abs(v) for v in lateral)
    deflection = [v / biggest for v in lateral] if biggest > 0.0 else lateral
    return ModeOut(
        frequency_hz=mode.frequency_hz,
        damping_ratio=mode.damping_ratio,
        shape=mode.shape,
        spine_deflection=deflection,
    )


def _modes(params: RobotParams, settings: RobotSettings, spine_length_m: float) -> ModesOut:
    stations = [0.0, min(cylinder_top_m(params), spine_length_m), spine_length_m]
    load, rate = settings.load_kg, settings.rate_feedback
    parallel = parallel_modes(params, spine_length_m, load_kg=load, rate_feedback=rate)
    serial = serial_modes(params, spine_length_m, load_kg=load, rate_feedback=rate)
    units = {name: "m" if name[0] in "LR" else "rad" for name in COORDINATES}
    units.update({name: "m" if name == "R" else "rad" for name in SERIAL_COORDINATES})
    return ModesOut(
        spine_length_m=spine_length_m,
        load_kg=settings.load_kg,
        rate_feedback=settings.rate_feedback,
        model_note=MODEL_NOTE,
        shape_stations_m=stations,
        shape_units=units,
        parallel=[_mode_out(m, stations) for m in parallel],
        serial=[_mode_out(m, stations) for m in serial],
        computed_at_unix_s=time.time(),
    )


def _prefilter_rad_s(params: RobotParams, settings: RobotSettings) -> float:
    return settings.prefilter_rad_s or params.control.prefilter_rad_s


def _step_out(step: LinearStep) -> StepOut:
    stride = max(1, math.ceil(step.t_s.size / STEP_POINTS_MAX))
    keep = np.arange(0, step.t_s.size, stride)
    return StepOut(
        robot=step.robot,
        step_rad=step.step_rad,
        endpoint_magnitude=step.endpoint_magnitude,
        base_magnitude=step.base_magnitude,
        t_s=step.t_s[keep].tolist(),
        theta1_rad=step.theta1_rad[keep].tolist(),
        theta1e_rad=step.theta1e_rad[keep].tolist(),
    )


def _steps(params: RobotParams, settings: RobotSettings, spine_length_m: float) -> StepsOut:
    # The console's prefilter and tachometer settings, as the robot runs them now.
    overrides: dict[str, object] = {"control.prefilter_rad_s": _prefilter_rad_s(params, settings)}
    if not settings.rate_feedback:
        overrides["control.rate_amplifier_gain"] = 0.0
    live = with_overrides(params, overrides)
    steps = {
        robot: linear_step(
            live, robot=robot, spine_length_m=spine_length_m, load_kg=settings.load_kg
        )
        for robot in ("parallel", "serial")
    }
    return StepsOut(
        spine_length_m=spine_length_m,
        load_kg=settings.load_kg,
        prefilter_rad_s=live.control.prefilter_rad_s,
        rate_feedback=settings.rate_feedback,
        model_note=STEP_NOTE,
        parallel=_step_out(steps["parallel"]),
        serial=_step_out(steps["serial"]),
        computed_at_unix_s=time.time(),
    )


def _load_case(settings: RobotSettings) -> LoadCase:
    return LoadCase.robot(load_mass_kg=settings.load_kg, gravity=settings.gravity)


def _fixed_spine_force_n(
    params: RobotParams, settings: RobotSettings, spine_length_m: float
) -> float | None:
    """The spine force at a spine length when it does not follow the pose, N; None when the
    active spine tracks the eq 4.5 minimum."""
    if settings.spine_mode == "passive":
        constants = plant_constants(params, settings.load_kg)
        return float(passive_spine_force(constants, spine_length_m))
    if settings.spine_reference == "minimum":
        return None
    return min(settings.spine_force_n, params.spine.active_force_max_n)


def _tracking_force_n(params: RobotParams, minimum_n: FloatArray) -> FloatArray:
    """The active spine's force when it tracks the minimum plus the margin (``sim.robot``)."""
    spine = params.spine
    result: FloatArray = np.clip(
        minimum_n + spine.min_force_margin_n, 0.0, spine.active_force_max_n
    )
    return result


def _statics(params: RobotParams, settings: RobotSettings) -> StaticsOut:
    g = params.geometry
    case = _load_case(settings)
    lengths = np.linspace(g.spine_length_min_m, g.spine_length_max_m, STATICS_LENGTHS)
    angles = np.linspace(0.0, g.spine_angle_max_rad, STATICS_ANGLES)
    minimum = statics_map(params, case, spine_length_m=lengths, spine_angle_rad=angles)
    fs_min = minimum.min_spine_force_n  # (n_length, n_angle), worst over α
    fixed = [_fixed_spine_force_n(params, settings, float(r)) for r in lengths]
    if any(f is None for f in fixed):
        # Tracking the minimum: the force differs at every α, so the tensions are taken on
        # statics_map's grid at each pose's own force.
        alphas = np.linspace(0.0, 2.0 * np.pi, BASE_ANGLE_SAMPLES, endpoint=False)
        r, beta, alpha = np.meshgrid(lengths, angles, alphas, indexing="ij")
        x = endpoint_from_spherical(r, beta, alpha)
        needed = min_spine_force(params, x, case)
        present = _tracking_force_n(params, needed)
        margin = (present - needed).min(axis=-1)
        force = present.max(axis=-1)
        tension = cable_tensions(params, x, present, case).max(axis=(-1, -2))
    else:
        force = np.array([np.full(angles.size, f) for f in fixed])
        tension = np.array(
            [
                statics_map(
                    params, case, spine_length_m=[r], spine_angle_rad=angles, spine_force_n=f
                ).max_tension_n[0]
                for r, f in zip(lengths, fixed, strict=True)
            ]
        )
        margin = force - fs_min
    curves = [
        StaticsCurve(
            spine_angle_rad=float(angles[j]),
            min_spine_force_n=fs_min[:, j].tolist(),
            spine_force_n=force[:, j].tolist(),
            spine_force_margin_n=margin[:, j].tolist(),
            max_tension_n=tension[:, j].tolist(),
            slack=(margin[:, j] < 0.0).tolist(),
        )
        for j in range(angles.size)
    ]
    return StaticsOut(
        model_note=STATICS_NOTE,
        load_kg=settings.load_kg,
        gravity=settings.gravity,
        spine_mode=settings.spine_mode,
        spine_reference=settings.spine_reference,
        spine_length_m=lengths.tolist(),
        curves=curves,
        worst_margin_n=float(margin.min()),
        slack_anywhere=bool(np.any(margin < 0.0)),
        computed_at_unix_s=time.time(),
    )


def _axes_out(axes: PrincipalAxes, frame: dict[str, FloatArray]) -> AxesOut:
    basis = np.stack([frame["radial"], frame["beta"], frame["alpha"]])  # rows: i_R, i_β, i_α
    columns = axes.vectors.T  # row k: the eigenvector of values[k]
    return AxesOut(
        values=axes.values.tolist(),
        vectors=columns.tolist(),
        vectors_spine_frame=(columns @ basis.T).tolist(),
    )


def _section(form: FloatArray, frame: dict[str, FloatArray]) -> list[Pair]:
    """The cut of the ellipsoid xᵀ·form·x = 1 by the i_R–i_β plane, as (radial, beta) points:
    along each unit d of the plane the surface is 1/√(dᵀ·form·d) from the centre."""
    points: list[Pair] = []
    for phi in np.linspace(0.0, 2.0 * np.pi, SECTION_POINTS):
        c, s = float(np.cos(phi)), float(np.sin(phi))
        d = c * frame["radial"] + s * frame["beta"]
        rho = 1.0 / math.sqrt(float(d @ form @ d))
        points.append((rho * c, rho * s))
    return points


def _in_plane(values: dict[str, float]) -> dict[str, Pair]:
    """Signed-direction values as (radial, beta) points (the ±alpha ones are out of the plane)."""
    unit = {
        "+radial": (1.0, 0.0),
        "-radial": (-1.0, 0.0),
        "+beta": (0.0, 1.0),
        "-beta": (0.0, -1.0),
    }
    return {k: (values[k] * u[0], values[k] * u[1]) for k, u in unit.items()}


def _pose(
    params: RobotParams, settings: RobotSettings, x: FloatArray, analysis_length_m: float
) -> PoseOut:
    length = float(np.linalg.norm(x))
    beta, alpha = (float(v) for v in spine_angles(x))
    needed = float(min_spine_force(params, x, _load_case(settings)))
    fixed = _fixed_spine_force_n(params, settings, length)
    force = float(_tracking_force_n(params, np.array(needed))) if fixed is None else fixed
    return PoseOut(
        endpoint_m=x.tolist(),
        spine_length_m=length,
        spine_angle_rad=beta,
        base_angle_rad=alpha,
        analysis_spine_length_m=analysis_length_m,
        min_spine_force_n=needed,
        spine_force_n=force,
        spine_force_margin_n=force - needed,
    )


def _version(key: dict[str, object]) -> str:
    text = json.dumps(key, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def analyze(
    params: RobotParams,
    settings: RobotSettings,
    endpoint_m: object,
    cache: AnalysisCache,
) -> AnalysisResponse:
    """Every analysis of the view for ``params`` run with ``settings`` at ``endpoint_m`` (m).

    Raises :class:`AnalysisUnavailableError` when ``endpoint_m`` is not a finite point above
    the base plane.
    """
    x = _endpoint(endpoint_m)
    length = _analysis_spine_length(params, float(np.linalg.norm(x)))
    prefilter = _prefilter_rad_s(params, settings)
    fixed_force = (
        settings.spine_force_n
        if settings.spine_mode == "active" and settings.spine_reference == "constant"
        else None
    )
    modes_key = (params, settings.load_kg, settings.rate_feedback, length)
    steps_key = (*modes_key, prefilter)
    statics_key = (
        params,
        settings.load_kg,
        settings.gravity,
        settings.spine_mode,
        settings.spine_reference,
        fixed_force,
    )
    modes, modes_hit = cache.modes(modes_key, lambda: _modes(params, settings, length))
    steps, steps_hit = cache.steps(steps_key, lambda: _steps(params, settings, length))
    statics, statics_hit = cache.statics(statics_key, lambda: _statics(params, settings))

    lc = lc_matrix(params, x)
    frame = spine_frame(x)
    power = power_effectiveness(params, x)
    compliance = relative_compliance(params, x)
    version = _version(
        {
            "params": dataclasses.asdict(params),
            "load_kg": settings.load_kg,
            "rate_feedback": settings.rate_feedback,
            "prefilter_rad_s": prefilter,
            "gravity": settings.gravity,
            "spine_mode": settings.spine_mode,
            "spine_reference": settings.spine_reference,
            "spine_force_n": fixed_force,
            "spine_length_m": length,
        }
    )
    return AnalysisResponse(
        config_version=version,
        computed_at_unix_s=time.time(),
        cached={"modes": modes_hit, "step": steps_hit, "statics": statics_hit},
        pose=_pose(params, settings, x, length),
        modes=modes,
        step=steps,
        power=PowerOut(
            model_note=POWER_NOTE,
            link=power.link,
            cable=power.cable,
            spine_force_ratio=power.spine_force_ratio,
            axes=_axes_out(power.axes, frame),
            link_section=_section(lc, frame),  # Fᵀ LC F = 1: semi-axes 1/√eig (eq 8.7)
            cable_points=_in_plane(power.cable),
        ),
        compliance=ComplianceOut(
            model_note=COMPLIANCE_NOTE,
            directional=compliance.directional,
            axes=_axes_out(compliance.axes, frame),
            # {LC u : |u| = 1}, i.e. xᵀ LC⁻² x = 1: semi-axes the eigenvalues (eq 8.17)
            section=_section(np.asarray(np.linalg.inv(lc @ lc), dtype=np.float64), frame),
            directional_points=_in_plane(
                {f"{sign}{k}": v for k, v in compliance.directional.items() for sign in "+-"}
            ),
        ),
        statics=statics,
    )
