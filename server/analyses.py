"""The ``spar analyze`` topics as JSON documents, and their human-readable tables.

Each ``*_document`` function returns the JSON contract of its topic (documented in the README);
each ``render_*`` function turns that document into a small table. Values are SI; a quantity
that is unbounded (no spine force keeps a cable taut, no cable limits the load) is ``null``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from sim.kinematics import (
    cable_lengths,
    endpoint_from_cable_lengths,
    endpoint_from_joint,
    joint_from_endpoint,
    spine_angles,
)
from sim.modes import parallel_modes
from sim.params import RobotParams
from sim.statics import LoadCase, solve_statics
from sim.statics_map import StaticsMap, statics_map
from sim.units import LBF_N
from sim.workspace import check_workspace

if TYPE_CHECKING:  # the simulated robot (numba kernels) loads only for the topics that run it
    from sim.power import PowerRun, PowerSaving
    from sim.step_response import StepResponse

__all__ = [
    "kinematics_document",
    "loop_document",
    "modes_document",
    "power_saving_document",
    "render_kinematics",
    "render_loop",
    "render_modes",
    "render_power_saving",
    "render_statics",
    "render_step",
    "render_workspace",
    "statics_document",
    "step_document",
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


def _pairs(values: list[complex]) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in values]


def modes_document(
    params: RobotParams, spine_lengths_m: list[float], *, load_kg: float = 0.0
) -> list[Document]:
    """Closed-loop modes (eq 9.13) at each spine length: frequencies, damping, shapes."""
    documents = []
    for length in spine_lengths_m:
        modes = parallel_modes(params, length, load_kg=load_kg)
        documents.append(
            {
                "spine_length_m": length,
                "load_kg": load_kg,
                "parallel_hz": [m.frequency_hz for m in modes],
                "parallel_damping": [m.damping_ratio for m in modes],
                "parallel_shapes": [m.shape for m in modes],
            }
        )
    return documents


def render_modes(documents: list[Document]) -> str:
    lines = ["R [m]    modes [Hz] (damping ratio)"]
    for doc in documents:
        modes = "  ".join(
            f"{f:6.2f} ({z:.3f})"
            for f, z in zip(doc["parallel_hz"], doc["parallel_damping"], strict=True)
        )
        lines.append(f"{doc['spine_length_m']:6.3f}   {modes}")
    return "\n".join(lines)


def loop_document(params: RobotParams) -> Document:
    """The chapter 6 loop figures (figs 6.3, 6.5, 6.6)."""
    from sim.loop_analysis import analyze_loops  # python-control takes ~1 s to import

    result = analyze_loops(params)
    return {
        "proportional": {
            "poles": _pairs(result.proportional_poles),
            "damping": result.proportional_damping,
            "natural_frequency_rad_s": result.proportional_natural_frequency_rad_s,
        },
        "pd": {
            "crossover_rad_s": result.pd_crossover_rad_s,
            "phase_margin_deg": result.pd_phase_margin_deg,
            "closed_loop_poles": _pairs(result.pd_closed_loop_poles),
        },
    }


def render_loop(document: Document) -> str:
    p, pd = document["proportional"], document["pd"]
    poles = ", ".join(f"{re:.1f}{im:+.1f}j" for re, im in p["poles"])
    closed = ", ".join(f"{re:.1f}" for re, _ in pd["closed_loop_poles"])
    return "\n".join(
        [
            f"proportional loop (gain 1000): poles {poles} rad/s, damping {p['damping']:.4f}",
            f"PD loop: crossover {pd['crossover_rad_s']:.1f} rad/s, phase margin "
            f"{pd['phase_margin_deg']:.1f}°, closed-loop poles {closed} rad/s",
        ]
    )


def step_document(response: StepResponse, *, load_kg: float, spine: str) -> Document:
    """Metrics and time series of a step (chapter 7, chapter 10 "Measurement Definitions")."""
    return {
        "axis": response.axis,
        "spine_length_m": response.spine_length_m,
        "load_kg": load_kg,
        "spine": spine,
        "metrics": {
            "rise_time_60_s": _finite_or_none(response.rise_time_60_s),
            "cable_overshoot": response.cable_overshoot,
            "endpoint_magnitude": response.endpoint_magnitude,
            "base_magnitude": response.base_magnitude,
            "spine_force_deviation": response.spine_force_deviation,
            "current_limited": response.current_limited,
        },
        "series": {
            "t_s": _floats(response.t_s),
            "cable_length_m": _floats(response.cable_length_m),
            "cable_length_cmd_m": _floats(response.cable_command_m),
            "theta1_rad": _floats(response.theta1_rad),
            "theta1e_rad": _floats(response.theta1e_rad),
            "spine_length_m": _floats(response.spine_length_series_m),
            "spine_force_n": _floats(response.spine_force_n),
        },
    }


def render_step(document: Document) -> str:
    m = document["metrics"]
    rise = m["rise_time_60_s"]
    return "\n".join(
        [
            f"{document['axis']} step at R = {document['spine_length_m']:.3f} m, "
            f"{document['load_kg']:g} kg load, {document['spine']} spine",
            f"cable 60% rise time    {'never' if rise is None else f'{rise:.3f} s'}",
            f"cable overshoot        {100 * m['cable_overshoot']:.1f} %",
            f"endpoint magnitude θ1e {100 * m['endpoint_magnitude']:.1f} % of the step",
            f"base magnitude θ1      {100 * m['base_magnitude']:.1f} % of the step",
            f"spine force deviation  {100 * m['spine_force_deviation']:.1f} %",
            f"current limited        {'yes' if m['current_limited'] else 'no'}",
        ]
    )


def power_saving_document(results: list[PowerSaving], *, load_kg: float) -> Document:
    """Passive 25 lbf spine vs minimum-force active spine on each trajectory (eqs 8.2–8.4)."""

    def run(r: PowerRun) -> Document:
        return {
            "motor_w": r.motor_w,
            "spine_w": r.spine_w,
            "total_w": r.total_w,
            "mean_spine_force_n": r.mean_spine_force_n,
            "tracking_error_rms_m": r.tracking_error_rms_m,
        }

    durations = np.array([r.duration_s for r in results])
    passive = float(np.average([r.passive.total_w for r in results], weights=durations))
    active = float(np.average([r.active_minimum.total_w for r in results], weights=durations))
    return {
        "load_kg": load_kg,
        "trajectories": [
            {
                "name": r.trajectory,
                "duration_s": r.duration_s,
                "passive": run(r.passive),
                "active_minimum": run(r.active_minimum),
                "saving": r.saving,
            }
            for r in results
        ],
        "total": {
            "passive_w": passive,
            "active_minimum_w": active,
            "saving": 1.0 - active / passive,
        },
    }


def render_power_saving(document: Document) -> str:
    lines = [
        f"load {document['load_kg']:g} kg: mean winding loss of all drives, W",
        f"{'trajectory':22s}{'passive':>10s}{'active min':>12s}{'saving':>9s}",
    ]
    for t in document["trajectories"]:
        lines.append(
            f"{t['name']:22s}{t['passive']['total_w']:10.2f}"
            f"{t['active_minimum']['total_w']:12.2f}{100 * t['saving']:8.0f}%"
        )
    total = document["total"]
    lines.append(
        f"{'all (time-weighted)':22s}{total['passive_w']:10.2f}{total['active_minimum_w']:12.2f}"
        f"{100 * total['saving']:8.0f}%"
    )
    return "\n".join(lines)
