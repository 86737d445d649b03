"""Endpoint trajectories: the chapter 7 shapes and waypoint paths, as functions of time.

Chapter 7 ("Trajectory Tracking") drew circles at .1 Hz, flat spirals (a small circle slowly
expanding: 3 in to 27 in in diameter), longitudinal spirals (a 27 in circle whose centre moves
50 in along the axis normal to its plane) and a 4 × 4 × 2 ft box (the 2 ft vertical) at .8 and
2 ft/s. A circle's plane is named by two base axes; the thesis' photographs face the robot, so
its circles lie in the vertical ``yz`` plane and its longitudinal spirals advance along x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from sim.kinematics import FloatArray
from sim.units import foot, inch

__all__ = [
    "Plane",
    "Trajectory",
    "box",
    "chapter7_trajectories",
    "circle",
    "flat_spiral",
    "longitudinal_spiral",
    "waypoints",
]

Plane = Literal["xy", "yz", "xz"]
_AXES = {"xy": (0, 1, 2), "yz": (1, 2, 0), "xz": (0, 2, 1)}
"""For each plane: its two in-plane axes and its normal."""


@dataclass(frozen=True, kw_only=True)
class Trajectory:
    """A path the endpoint follows: ``times_s`` (ascending, from 0) and ``positions_m``."""

    name: str
    times_s: FloatArray
    positions_m: FloatArray
    """(n, 3) endpoint positions, m, base frame."""

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1])

    def position_m(self, t_s: npt.ArrayLike) -> FloatArray:
        """Linear interpolation between the stored samples; held at the ends."""
        t = np.asarray(t_s, dtype=float)
        result: FloatArray = np.stack(
            [np.interp(t, self.times_s, self.positions_m[:, k]) for k in range(3)], axis=-1
        )
        return result


def _sample_times(duration_s: float, rate_hz: float) -> FloatArray:
    n = max(2, math.ceil(duration_s * rate_hz) + 1)
    return np.linspace(0.0, duration_s, n)


def _in_plane(center: FloatArray, plane: Plane, u: FloatArray, w: FloatArray) -> FloatArray:
    a, b, _ = _AXES[plane]
    points = np.repeat(center[np.newaxis, :], u.size, axis=0)
    points[:, a] += u
    points[:, b] += w
    return points


def circle(
    *,
    center_m: npt.ArrayLike,
    radius_m: float,
    frequency_hz: float,
    revolutions: float = 1.0,
    plane: Plane = "yz",
    rate_hz: float = 100.0,
    name: str = "circle",
) -> Trajectory:
    """A circle starting at angle 0 (the first in-plane axis), counter-clockwise."""
    return flat_spiral(
        center_m=center_m,
        radius_start_m=radius_m,
        radius_end_m=radius_m,
        frequency_hz=frequency_hz,
        revolutions=revolutions,
        plane=plane,
        rate_hz=rate_hz,
        name=name,
    )


def flat_spiral(
    *,
    center_m: npt.ArrayLike,
    radius_start_m: float,
    radius_end_m: float,
    frequency_hz: float,
    revolutions: float,
    plane: Plane = "yz",
    rate_hz: float = 100.0,
    name: str = "flat_spiral",
) -> Trajectory:
    """A spiral in one plane whose radius changes linearly with the angle."""
    duration = revolutions / frequency_hz
    t = _sample_times(duration, rate_hz)
    phase = 2.0 * math.pi * frequency_hz * t
    radius = radius_start_m + (radius_end_m - radius_start_m) * t / duration
    center = np.asarray(center_m, dtype=float)
    points = _in_plane(center, plane, radius * np.cos(phase), radius * np.sin(phase))
    return Trajectory(name=name, times_s=t, positions_m=points)


def longitudinal_spiral(
    *,
    center_m: npt.ArrayLike,
    radius_m: float,
    length_m: float,
    frequency_hz: float,
    revolutions: float,
    plane: Plane = "yz",
    rate_hz: float = 100.0,
    name: str = "longitudinal_spiral",
) -> Trajectory:
    """A circle whose centre advances ``length_m`` along the plane's normal, centred on
    ``center_m``."""
    base = circle(
        center_m=center_m,
        radius_m=radius_m,
        frequency_hz=frequency_hz,
        revolutions=revolutions,
        plane=plane,
        rate_hz=rate_hz,
    )
    normal = _AXES[plane][2]
    points = base.positions_m.copy()
    points[:, normal] += length_m * (base.times_s / base.duration_s - 0.5)
    return Trajectory(name=name, times_s=base.times_s, positions_m=points)


def box(
    *,
    center_m: npt.ArrayLike,
    size_m: npt.ArrayLike,
    speed_m_s: float,
    rate_hz: float = 100.0,
    name: str = "box",
) -> Trajectory:
    """The edges of an axis-aligned box at constant speed: the bottom square, up, the top
    square, and down — every edge once or twice, as the thesis retraced some."""
    center = np.asarray(center_m, dtype=float)
    half = 0.5 * np.asarray(size_m, dtype=float)
    corners = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, -1)]
    corners += [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1), (-1, -1, 1), (-1, -1, -1)]
    vertices = center + half * np.array(corners, dtype=float)
    return waypoints_at_speed(vertices, speed_m_s, rate_hz=rate_hz, name=name)


def waypoints_at_speed(
    vertices_m: npt.ArrayLike, speed_m_s: float, *, rate_hz: float = 100.0, name: str
) -> Trajectory:
    """Straight lines through ``vertices_m`` at a constant speed."""
    vertices = np.asarray(vertices_m, dtype=float)
    lengths = np.linalg.norm(np.diff(vertices, axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(lengths / speed_m_s)])
    return waypoints(times, vertices, rate_hz=rate_hz, name=name)


def waypoints(
    times_s: npt.ArrayLike,
    positions_m: npt.ArrayLike,
    *,
    interpolation: Literal["linear", "smooth"] = "linear",
    rate_hz: float = 100.0,
    name: str = "waypoints",
) -> Trajectory:
    """Through given points at given times: straight lines, or a smoothstep in each segment
    (zero velocity at every waypoint)."""
    times = np.asarray(times_s, dtype=float) - float(np.asarray(times_s, dtype=float)[0])
    points = np.asarray(positions_m, dtype=float)
    t = _sample_times(float(times[-1]), rate_hz)
    if interpolation == "linear":
        samples = np.stack([np.interp(t, times, points[:, k]) for k in range(3)], axis=-1)
    else:
        index = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        span = times[index + 1] - times[index]
        s = np.clip((t - times[index]) / span, 0.0, 1.0)
        blend = s * s * (3.0 - 2.0 * s)
        samples = points[index] + blend[:, np.newaxis] * (points[index + 1] - points[index])
    return Trajectory(name=name, times_s=t, positions_m=samples)


def chapter7_trajectories() -> list[Trajectory]:
    """The shapes of chapter 7 for the thesis robot, centred 55 in above the pivot."""
    center = np.array([0.0, 0.0, inch(55.0)])
    radius = inch(13.5)  # 27 in diameter
    return [
        circle(center_m=center, radius_m=radius, frequency_hz=0.1, revolutions=1.0),
        flat_spiral(
            center_m=center,
            radius_start_m=inch(1.5),
            radius_end_m=radius,
            frequency_hz=0.1,
            revolutions=3.0,
        ),
        longitudinal_spiral(
            center_m=center, radius_m=radius, length_m=inch(50.0), frequency_hz=0.1, revolutions=5.0
        ),
        box(
            center_m=center,
            size_m=(foot(4), foot(4), foot(2)),
            speed_m_s=foot(0.8),
            name="box_slow",
        ),
        box(
            center_m=center,
            size_m=(foot(4), foot(4), foot(2)),
            speed_m_s=foot(2.0),
            name="box_fast",
        ),
    ]
