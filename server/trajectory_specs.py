"""Trajectory uploads: the JSON shapes of chapter 7 and waypoint lists, and CSV files.

Each spec is a pydantic model with a ``kind`` discriminator; :func:`build` turns one into a
:class:`sim.trajectories.Trajectory`. CSV uploads have the header ``t_s,x_m,y_m,z_m`` with an
optional ``spine_force_n`` column. Anything malformed raises :class:`SpecError` with a message
that says where.
"""

from __future__ import annotations

import csv
import io
import itertools
import math
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from sim import trajectories
from sim.trajectories import Trajectory

__all__ = ["SpecError", "TrajectorySpec", "build", "parse_csv"]

MAX_DURATION_S = 600.0
Coordinate = Annotated[float, Field(ge=-100.0, le=100.0, allow_inf_nan=False)]
"""A base-frame coordinate, m; the robot reaches about 2 m, so ±100 m only keeps it finite."""
Position = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]
Plane = Literal["xy", "yz", "xz"]


class SpecError(ValueError):
    """An upload that cannot be turned into a trajectory."""


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(default="trajectory", min_length=1, max_length=80)


class Waypoint(BaseModel):
    model_config = ConfigDict(extra="forbid")
    t_s: float = Field(ge=0.0, le=MAX_DURATION_S)
    position_m: Position
    spine_force_n: float | None = Field(default=None, ge=0.0)


class WaypointsSpec(_Spec):
    kind: Literal["waypoints"]
    points: list[Waypoint] = Field(min_length=2, max_length=100_000)
    interpolation: Literal["linear", "smooth"] = "linear"


class CircleSpec(_Spec):
    kind: Literal["circle"]
    center_m: Position
    radius_m: float = Field(gt=0.0, le=2.0)
    frequency_hz: float = Field(gt=0.0, le=5.0)
    revolutions: float = Field(default=1.0, gt=0.0, le=100.0)
    plane: Plane = "xy"


class FlatSpiralSpec(_Spec):
    kind: Literal["flat_spiral"]
    center_m: Position
    radius_start_m: float = Field(ge=0.0, le=2.0)
    radius_end_m: float = Field(ge=0.0, le=2.0)
    frequency_hz: float = Field(gt=0.0, le=5.0)
    revolutions: float = Field(gt=0.0, le=100.0)
    plane: Plane = "xy"


class LongitudinalSpiralSpec(_Spec):
    kind: Literal["longitudinal_spiral"]
    center_m: Position
    radius_m: float = Field(gt=0.0, le=2.0)
    length_m: float = Field(gt=0.0, le=4.0)
    frequency_hz: float = Field(gt=0.0, le=5.0)
    revolutions: float = Field(gt=0.0, le=100.0)
    plane: Plane = "xy"


class BoxSpec(_Spec):
    kind: Literal["box"]
    center_m: Position
    size_m: Position
    speed_m_s: float = Field(gt=0.0, le=2.0)


TrajectorySpec = Annotated[
    WaypointsSpec | CircleSpec | FlatSpiralSpec | LongitudinalSpiralSpec | BoxSpec,
    Field(discriminator="kind"),
]


def _finite(values: list[float], what: str) -> None:
    if not all(math.isfinite(v) for v in values):
        raise SpecError(f"{what} must be finite numbers")


def build(
    spec: WaypointsSpec | CircleSpec | FlatSpiralSpec | LongitudinalSpiralSpec | BoxSpec,
) -> tuple[Trajectory, np.ndarray | None]:
    """The trajectory of ``spec``, and its spine force per sample (None: not given)."""
    if isinstance(spec, WaypointsSpec):
        times = [p.t_s for p in spec.points]
        if any(b <= a for a, b in itertools.pairwise(times)):
            raise SpecError("points: t_s must increase strictly from one point to the next")
        positions = [p.position_m for p in spec.points]
        for k, point in enumerate(positions):
            _finite(point, f"points[{k}].position_m")
        trajectory = trajectories.waypoints(
            times, positions, interpolation=spec.interpolation, name=spec.name
        )
        given = [p.spine_force_n for p in spec.points]
        forces = [f for f in given if f is not None]
        if not forces:
            return trajectory, None
        if len(forces) != len(given):
            raise SpecError("points: give spine_force_n on every point or on none")
        return trajectory, np.interp(trajectory.times_s, np.array(times) - times[0], forces)
    _finite(spec.center_m, "center_m")
    if isinstance(spec, CircleSpec):
        result = trajectories.circle(
            center_m=spec.center_m,
            radius_m=spec.radius_m,
            frequency_hz=spec.frequency_hz,
            revolutions=spec.revolutions,
            plane=spec.plane,
            name=spec.name,
        )
    elif isinstance(spec, FlatSpiralSpec):
        result = trajectories.flat_spiral(
            center_m=spec.center_m,
            radius_start_m=spec.radius_start_m,
            radius_end_m=spec.radius_end_m,
            frequency_hz=spec.frequency_hz,
            revolutions=spec.revolutions,
            plane=spec.plane,
            name=spec.name,
        )
    elif isinstance(spec, LongitudinalSpiralSpec):
        result = trajectories.longitudinal_spiral(
            center_m=spec.center_m,
            radius_m=spec.radius_m,
            length_m=spec.length_m,
            frequency_hz=spec.frequency_hz,
            revolutions=spec.revolutions,
            plane=spec.plane,
            name=spec.name,
        )
    else:
        if min(spec.size_m) <= 0.0:
            raise SpecError("size_m: every side must be > 0 m")
        result = trajectories.box(
            center_m=spec.center_m, size_m=spec.size_m, speed_m_s=spec.speed_m_s, name=spec.name
        )
    if result.duration_s > MAX_DURATION_S:
        raise SpecError(
            f"the trajectory lasts {result.duration_s:.4g} s; at most {MAX_DURATION_S:g}"
        )
    return result, None


def parse_csv(text: str, *, name: str = "csv") -> tuple[Trajectory, np.ndarray | None]:
    """A trajectory from ``t_s,x_m,y_m,z_m[,spine_force_n]`` rows (linear between them)."""
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        raise SpecError(f"the CSV cannot be read: {exc}") from None
    if not rows:
        raise SpecError("the CSV is empty")
    header = [h.strip() for h in rows[0]]
    if header not in (["t_s", "x_m", "y_m", "z_m"], ["t_s", "x_m", "y_m", "z_m", "spine_force_n"]):
        raise SpecError("the CSV header must be t_s,x_m,y_m,z_m[,spine_force_n]")
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise SpecError(f"line {line}: {len(row)} values, the header has {len(header)}")
        try:
            numbers = [float(cell) for cell in row]
        except ValueError:
            raise SpecError(f"line {line}: every value must be a number") from None
        _finite(numbers, f"line {line}")
        values.append(numbers)
    if len(values) < 2:
        raise SpecError("the CSV needs at least two rows of points")
    data = np.array(values)
    if np.any(np.diff(data[:, 0]) <= 0.0):
        raise SpecError("t_s must increase strictly from row to row")
    if data[-1, 0] - data[0, 0] > MAX_DURATION_S:
        raise SpecError(f"the trajectory lasts more than {MAX_DURATION_S:g} s")
    if len(header) == 5 and np.any(data[:, 4] < 0.0):
        raise SpecError("spine_force_n must be ≥ 0 N")
    trajectory = trajectories.waypoints(data[:, 0], data[:, 1:4], name=name)
    if len(header) == 4:
        return trajectory, None
    return trajectory, np.interp(trajectory.times_s, data[:, 0] - data[0, 0], data[:, 4])
