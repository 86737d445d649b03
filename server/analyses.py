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

from sim.compliance import ComplianceMap, compliance_map
from sim.effectiveness import SPINE_CONSTANT_RATIO, EffectivenessMap, effectiveness_map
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
    from sim.chapter10 import FrequencyResponses, LinearStep, Robot, Sweep
    from sim.power import PowerRun, PowerSaving
    from sim.step_response import StepResponse

__all__ = [
    "chapter10_document",
    "compliance_document",
    "kinematics_document",
    "loop_document",
    "modes_document",
    "power_document",
    "power_saving_document",
    "render_chapter10",
    "render_compliance",
    "render_kinematics",
    "render_loop",
    "render_modes",
    "render_power",
    "render_power_saving",
    "render_serial_modes",
    "render_statics",
    "render_step",
    "render_workspace",
    "serial_modes_document",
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


def _grid_rows(values: npt.ArrayLike) -> Any:
    """An array as nested lists of floats, ``None`` (JSON ``null``) where a value is not finite."""
    array = np.asarray(values, dtype=float)
    if array.ndim == 0:
        return _finite_or_none(float(array))
    return [_grid_rows(row) for row in array]


def _principal_document(values: npt.ArrayLike, vectors: npt.ArrayLike) -> Document:
    # Eigenvectors are the columns of ``vectors``; JSON lists each as one [x, y, z].
    return {
        "lc_eigenvalues": _grid_rows(values),
        "directions": _grid_rows(np.swapaxes(np.asarray(vectors), -1, -2)),
    }


def power_document(
    params: RobotParams,
    *,
    spine_length_m: npt.ArrayLike,
    spine_angle_rad: npt.ArrayLike,
    base_angle_rad: float = 0.0,
    spine_constant_ratio: float = SPINE_CONSTANT_RATIO,
) -> tuple[Document, EffectivenessMap]:
    """Power effectiveness of the link and cable cases on a spine length × angle grid (eqs
    8.7–8.12, fig 8.1; zero gravity), and the map it came from. Grids are [length][angle]."""
    grid = effectiveness_map(
        params,
        spine_length_m=spine_length_m,
        spine_angle_rad=spine_angle_rad,
        base_angle_rad=base_angle_rad,
        spine_constant_ratio=spine_constant_ratio,
    )
    principal = _principal_document(grid.axes.values, grid.axes.vectors)
    principal["effectiveness"] = _grid_rows(1.0 / np.sqrt(grid.axes.values))
    document: Document = {
        "spine_length_m": _floats(grid.spine_length_m),
        "spine_angle_rad": _floats(grid.spine_angle_rad),
        "base_angle_rad": grid.base_angle_rad,
        "gravity": False,
        "spine_constant_ratio": grid.spine_constant_ratio,
        "link": {key: _grid_rows(values) for key, values in grid.link.items()},
        "cable": {key: _grid_rows(values) for key, values in grid.cable.items()},
        "spine_force_ratio": {
            key: _grid_rows(values) for key, values in grid.spine_force_ratio.items()
        },
        "principal": principal,
        "spine_power_ratio": _grid_rows(grid.spine_power_ratio),
    }
    return document, grid


def _grid_table(document: Document, header: str, columns: list[list[list[Any]]]) -> list[str]:
    lines = [header]
    for i, length in enumerate(document["spine_length_m"]):
        for j, angle in enumerate(document["spine_angle_rad"]):
            cells = "".join(f"{_fmt(column[i][j], 3):>8}" for column in columns)
            lines.append(f"{length:7.3f} {math.degrees(angle):5.0f}° {cells}")
    return lines


def render_power(document: Document) -> str:
    """One row per grid pose: link and cable effectiveness by direction, and eq 8.12's ratio."""
    keys = ("+radial", "-radial", "+beta", "-beta", "+alpha", "-alpha")
    names = {"radial": "R", "beta": "β", "alpha": "α"}
    header = (
        "  R [m]     β "
        + "".join(f"{'link ' + names[k]:>8}" for k in ("radial", "beta", "alpha"))
        + "".join(f"{'cbl ' + k[0] + names[k[1:]]:>8}" for k in keys)
        + f"{'Pt/Fs²':>8}"
    )
    columns = [document["link"][f"+{k}"] for k in ("radial", "beta", "alpha")]
    columns += [document["cable"][k] for k in keys] + [document["spine_power_ratio"]]
    title = (
        "power effectiveness |Fe|/(Kw·√P) (eqs 8.7, 8.9), zero gravity, base angle "
        f"{math.degrees(document['base_angle_rad']):g}°\n"
        "cbl: cable case, minimum-force active spine with Ks/Km = "
        f"{document['spine_constant_ratio']:.4g}; Pt/Fs²: eq 8.12's Pt·Km²/Fs², no load"
    )
    return "\n".join([title, *_grid_table(document, header, columns)])


def compliance_document(
    params: RobotParams,
    *,
    spine_length_m: npt.ArrayLike,
    spine_angle_rad: npt.ArrayLike,
    base_angle_rad: float = 0.0,
) -> tuple[Document, ComplianceMap]:
    """Relative endpoint compliance on a spine length × angle grid (eq 8.17, figs 8.2–8.3), and
    the map it came from. Grids are [length][angle]."""
    grid = compliance_map(
        params,
        spine_length_m=spine_length_m,
        spine_angle_rad=spine_angle_rad,
        base_angle_rad=base_angle_rad,
    )
    document: Document = {
        "spine_length_m": _floats(grid.spine_length_m),
        "spine_angle_rad": _floats(grid.spine_angle_rad),
        "base_angle_rad": grid.base_angle_rad,
        "directional": {key: _grid_rows(values) for key, values in grid.directional.items()},
        "principal": _principal_document(grid.axes.values, grid.axes.vectors),
    }
    return document, grid


def render_compliance(document: Document) -> str:
    """One row per grid pose: compliance along i_R, i_β, i_α and LC's eigenvalues."""
    header = "  R [m]     β " + "".join(
        f"{name:>8}" for name in ("radial", "β", "α", "eig 1", "eig 2", "eig 3")
    )
    eig = np.asarray(document["principal"]["lc_eigenvalues"], dtype=float)
    columns = [document["directional"][k] for k in ("radial", "beta", "alpha")]
    columns += [eig[..., k].tolist() for k in range(3)]
    title = (
        "relative endpoint compliance Ka·δx/F (eq 8.17; stiffness is its inverse), base angle "
        f"{math.degrees(document['base_angle_rad']):g}°"
    )
    return "\n".join([title, *_grid_table(document, header, columns)])


def serial_modes_document(
    params: RobotParams, spine_lengths_m: list[float], *, load_kg: float = 0.0
) -> list[Document]:
    """The equivalent serial robot's closed-loop modes (ch 9, Appendix 9.4, Table 9.3) beside
    the parallel robot's, at each spine length; Table 9.3's values where it has the length."""
    from sim.serial import TABLE_9_3_HZ, serial_modes
    from sim.units import inch

    documents = []
    for length in spine_lengths_m:
        serial = serial_modes(params, length, load_kg=load_kg)
        parallel = parallel_modes(params, length, load_kg=load_kg)
        table = next(
            (hz for r_in, hz in TABLE_9_3_HZ.items() if abs(inch(r_in) - length) < 1e-6), None
        )
        documents.append(
            {
                "spine_length_m": length,
                "load_kg": load_kg,
                "serial_hz": [m.frequency_hz for m in serial],
                "serial_damping": [m.damping_ratio for m in serial],
                "serial_shapes": [m.shape for m in serial],
                "parallel_hz": [m.frequency_hz for m in parallel],
                "table_9_3_hz": list(table) if table is not None and load_kg == 0.0 else None,
            }
        )
    return documents


def render_serial_modes(documents: list[Document]) -> str:
    lines = ["R [m]    serial modes [Hz] (damping)       parallel [Hz]    Table 9.3 [Hz]"]
    for doc in documents:
        serial = "  ".join(
            f"{f:6.2f} ({z:.3f})"
            for f, z in zip(doc["serial_hz"], doc["serial_damping"], strict=True)
        )
        parallel = " ".join(f"{f:5.2f}" for f in doc["parallel_hz"][:2])
        table = doc["table_9_3_hz"]
        thesis = " ".join(f"{f:4.1f}" for f in table) if table else "—"
        lines.append(f"{doc['spine_length_m']:6.3f}   {serial:32s}  {parallel:15s}  {thesis}")
    return "\n".join(lines)


def _step_summary(step: LinearStep) -> Document:
    return {
        "robot": step.robot,
        "load_kg": step.load_kg,
        "step_rad": step.step_rad,
        "endpoint_magnitude": step.endpoint_magnitude,
        "base_magnitude": step.base_magnitude,
    }


def _sweep_document(sweep: Sweep) -> Document:
    def cases(table: dict[tuple[Robot, bool], tuple[float, ...]]) -> Document:
        return {
            f"{robot}_{'loaded' if loaded else 'unloaded'}": list(series)
            for (robot, loaded), series in table.items()
        }

    return {
        "parameter": sweep.parameter,
        "values": list(sweep.values),
        "endpoint_magnitude": cases(sweep.endpoint_magnitude),
        "base_magnitude": cases(sweep.base_magnitude),
    }


def _frequency_document(fr: FrequencyResponses) -> Document:
    return {
        "robot": fr.robot,
        "load_kg": fr.load_kg,
        "actuator_loop_peak": float(fr.reference_to_actuator.max()),
        "endpoint_peak": float(fr.reference_to_endpoint.max()),
        "endpoint_peak_rad_s": float(fr.omega_rad_s[int(np.argmax(fr.reference_to_endpoint))]),
    }


def chapter10_document(
    nominal: list[LinearStep], sweeps: list[Sweep], frequency: list[FrequencyResponses]
) -> Document:
    """Chapter 10's comparison: the nominal 70 in steps (both robots, unloaded and 2 lbm), the
    three studies of figs 10.6–10.11, and the peaks of the frequency responses (figs 10.4/10.5).
    Magnitudes are fractions of the step (ch 10 "Measurement Definitions")."""
    return {
        "spine_length_m": nominal[0].spine_length_m,
        "steps": [_step_summary(step) for step in nominal],
        "sweeps": [_sweep_document(sweep) for sweep in sweeps],
        "frequency_responses": [_frequency_document(fr) for fr in frequency],
    }


def render_chapter10(document: Document) -> str:
    lines = [f"steps at R = {document['spine_length_m']:.3f} m (fraction of the step)"]
    lines.append("robot     load [kg]  endpoint  base")
    for step in document["steps"]:
        lines.append(
            f"{step['robot']:9s} {step['load_kg']:8.3f}   {step['endpoint_magnitude']:7.3f}"
            f"  {step['base_magnitude']:6.3f}"
        )
    for sweep in document["sweeps"]:
        lines.append(f"endpoint magnitude against {sweep['parameter']}: {sweep['values']}")
        for case, series in sweep["endpoint_magnitude"].items():
            lines.append(f"  {case:18s} " + " ".join(f"{v:6.3f}" for v in series))
    lines.append("frequency responses: peak |L/Lref|, peak |θ1e/θref| at ω")
    for fr in document["frequency_responses"]:
        lines.append(
            f"  {fr['robot']:9s} {fr['load_kg']:6.3f} kg  {fr['actuator_loop_peak']:.3f}"
            f"  {fr['endpoint_peak']:6.2f} at {fr['endpoint_peak_rad_s']:.1f} rad/s"
        )
    return "\n".join(lines)
