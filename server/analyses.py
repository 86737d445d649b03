"""The ``spar analyze`` topics as JSON documents, and their human-readable tables.

Each ``*_document`` function returns the JSON contract of its topic (documented in the README);
each ``render_*`` function turns that document into a small table. Values are SI; a quantity
that is unbounded (no spine force keeps a cable taut, no cable limits the load) is ``null``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from sim.kinematics import (
    cable_lengths,
    endpoint_from_cable_lengths,
    endpoint_from_joint,
    joint_from_endpoint,
    spine_angles,
)
from sim.params import RobotParams
from sim.statics import LoadCase, solve_statics
from sim.statics_map import StaticsMap, statics_map
from sim.units import LBF_N
from sim.workspace import check_workspace

__all__ = [
    "kinematics_document",
    "render_kinematics",
    "render_statics",
    "render_workspace",
    "statics_document",
    "workspace_document",
]

Document = dict[str, Any]


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _floats(values: npt.ArrayLike) -> list[float]:
    return [float(v) for v in np.asarray(values, dtype=float).ravel()]


def kinematics_document(
    params: RobotParams,
    *,
    endpoint_m: npt.ArrayLike | None = None,
    joint: npt.ArrayLike | None = None,
    cable_lengths_m: npt.ArrayLike | None = None,
) -> Document:
    """The pose from exactly one entry point: an endpoint (m), joint (R m, θ1 rad, θ2 rad) or
    cable lengths (m)."""
    given = [v for v in (endpoint_m, joint, cable_lengths_m) if v is not None]
    if len(given) != 1:
        raise ValueError("give exactly one of endpoint, joint or cable lengths")
    rb = params.geometry.base_radius_m
    if joint is not None:
        x = endpoint_from_joint(joint)
    elif cable_lengths_m is not None:
        x = endpoint_from_cable_lengths(cable_lengths_m, rb)
    else:
        x = np.asarray(endpoint_m, dtype=float)
    q = joint_from_endpoint(x)
    beta, alpha = spine_angles(x)
    check = check_workspace(params, x)
    return {
        "endpoint_m": _floats(x),
        "joint": {
            "spine_length_m": float(q[0]),
            "theta1_rad": float(q[1]),
            "theta2_rad": float(q[2]),
            "spine_angle_rad": float(beta),
            "base_angle_rad": float(alpha),
        },
        "cable_lengths_m": _floats(cable_lengths(x, rb)),
        "in_workspace": check.inside,
        "reason": None if check.reason is None else str(check.reason),
        "reason_detail": check.detail,
    }


def statics_document(
    params: RobotParams,
    endpoint_m: npt.ArrayLike,
    case: LoadCase,
    *,
    spine_force_n: float | None = None,
) -> Document:
    """Tensions (positive pulling), minimum spine force (eq 4.5) and maximum load (eq 4.6)."""
    result = solve_statics(params, endpoint_m, case, spine_force_n=spine_force_n)
    return {
        "cable_tension_n": list(result.cable_tension_n),
        "min_spine_force_n": _finite_or_none(result.min_spine_force_n),
        "max_load_n": _finite_or_none(result.max_load_n),
        "taut": result.taut,
        "spine_force_n": _finite_or_none(result.spine_force_n),
    }


def workspace_document(
    params: RobotParams,
    case: LoadCase,
    *,
    spine_length_m: npt.ArrayLike,
    spine_angle_rad: npt.ArrayLike,
    spine_force_n: float | None = None,
) -> tuple[Document, StaticsMap]:
    """The worst-case statics grid (figs 4.2–4.6) and the map it came from."""
    grid = statics_map(
        params,
        case,
        spine_length_m=spine_length_m,
        spine_angle_rad=spine_angle_rad,
        spine_force_n=spine_force_n,
    )

    def rows(values: npt.NDArray[Any]) -> list[list[Any]]:
        return [[_finite_or_none(float(v)) for v in row] for row in values]

    document: Document = {
        "spine_length_m": _floats(grid.spine_length_m),
        "spine_angle_rad": _floats(grid.spine_angle_rad),
        "max_tension_n": rows(grid.max_tension_n),
        "min_spine_force_n": rows(grid.min_spine_force_n),
        "spine_force_n": spine_force_n,
        "load_kg": case.load_mass_kg,
        "counterbalance": case.counterbalance,
        "gravity": case.spine_gravity or case.load_gravity,
        "taut": None if grid.taut is None else [[bool(v) for v in row] for row in grid.taut],
    }
    return document, grid


def _fmt(value: float | None, digits: int = 4) -> str:
    return "unbounded" if value is None else f"{value:.{digits}g}"


def render_kinematics(document: Document) -> str:
    """A small table of a kinematics document."""
    joint = document["joint"]
    lines = [
        "endpoint        x, y, z   " + "  ".join(f"{v:.4f}" for v in document["endpoint_m"]) + " m",
        f"spine length    R         {joint['spine_length_m']:.4f} m",
        f"gimbal angles   θ1, θ2    {joint['theta1_rad']:.4f}  {joint['theta2_rad']:.4f} rad",
        f"spine angle     β         {math.degrees(joint['spine_angle_rad']):.2f}°",
        f"base angle      α         {math.degrees(joint['base_angle_rad']):.2f}°",
        "cable lengths   L1..L3    "
        + "  ".join(f"{v:.4f}" for v in document["cable_lengths_m"])
        + " m",
    ]
    if document["in_workspace"]:
        lines.append("workspace       inside")
    else:
        lines.append(f"workspace       outside: {document['reason']} ({document['reason_detail']})")
    return "\n".join(lines)


def render_statics(document: Document) -> str:
    """A small table of a statics document (N, with lbf beside it)."""

    def both(value: float | None) -> str:
        return "unbounded" if value is None else f"{value:8.3f} N  ({value / LBF_N:7.3f} lbf)"

    tensions = document["cable_tension_n"]
    lines = [f"cable {i} tension  {both(t)}" for i, t in enumerate(tensions, start=1)]
    lines += [
        f"spine force      {both(document['spine_force_n'])}",
        f"min spine force  {both(document['min_spine_force_n'])}   (eq 4.5)",
        f"max load         {both(document['max_load_n'])}   (eq 4.6)",
        f"all cables taut  {'yes' if document['taut'] else 'NO'}",
    ]
    return "\n".join(lines)


def render_workspace(document: Document) -> str:
    """Two small tables: max tension and min spine force by spine length × angle (N)."""
    angles = [math.degrees(a) for a in document["spine_angle_rad"]]
    header = "R [m] \\ β  " + "".join(f"{a:>9.0f}°" for a in angles)
    spine = document["spine_force_n"]
    title = (
        f"max cable tension [N] at {'the minimum spine force' if spine is None else f'{spine:g} N'}"
    )
    blocks = []
    for name, key in ((title, "max_tension_n"), ("min spine force [N]", "min_spine_force_n")):
        lines = [name, header]
        for length, row in zip(document["spine_length_m"], document[key], strict=True):
            lines.append(f"{length:9.3f}  " + "".join(f"{_fmt(v):>10}" for v in row))
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)
