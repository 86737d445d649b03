"""PNG figures of the analyses, drawn with matplotlib's non-interactive Agg backend."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

from sim.compliance import ComplianceMap
from sim.effectiveness import EffectivenessMap, pose_grid
from sim.kinematics import FloatArray
from sim.params import RobotParams
from sim.statics_map import StaticsMap
from sim.units import FOOT_M, LBF_N

if TYPE_CHECKING:
    from sim.chapter10 import FrequencyResponses, LinearStep, Sweep
    from sim.step_response import StepResponse

__all__ = [
    "plot_chapter10",
    "plot_compliance",
    "plot_frequency_responses",
    "plot_loops",
    "plot_mode_shapes",
    "plot_power_effectiveness",
    "plot_serial_mode_shapes",
    "plot_statics_map",
    "plot_step",
]


def plot_statics_map(grid: StaticsMap, path: Path, *, title: str) -> None:
    """Max cable tension and min spine force against spine length, one line per spine angle —
    the layout of the thesis' figs 4.2–4.6 — with lbf on the right-hand axes."""
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    tension_ax, force_ax = fig.subplots(1, 2)
    lengths = grid.spine_length_m
    for j, angle in enumerate(grid.spine_angle_rad):
        label = f"β = {math.degrees(angle):.0f}°"
        (line,) = tension_ax.plot(lengths, grid.max_tension_n[:, j], marker=".", label=label)
        force_ax.plot(lengths, grid.min_spine_force_n[:, j], marker=".", label=label)
        if grid.taut is not None and not grid.taut[:, j].all():
            slack = ~grid.taut[:, j]
            tension_ax.plot(
                lengths[slack], grid.max_tension_n[slack, j], "x", color=line.get_color(), ms=9
            )
    spine = grid.spine_force_n
    tension_ax.set_title(
        "max cable tension at "
        + ("the minimum spine force" if spine is None else f"{spine:g} N")
        + ("\n(× = a cable goes slack)" if grid.taut is not None else "")
    )
    force_ax.set_title("minimum spine force (eq 4.5)")
    if spine is not None:
        force_ax.axhline(spine, color="black", linestyle="--", linewidth=1, label="spine force")
    for ax, name in ((tension_ax, "tension [N]"), (force_ax, "spine force [N]")):
        ax.set_xlabel("spine length R [m]")
        ax.set_ylabel(name)
        ax.grid(visible=True, alpha=0.3)
        ax.set_ylim(bottom=0.0)
        ax.secondary_yaxis(
            "right", functions=(lambda n: n / LBF_N, lambda f: f * LBF_N)
        ).set_ylabel("[lbf]")
        ax.secondary_xaxis(
            "top", functions=(lambda m: m / FOOT_M, lambda ft: ft * FOOT_M)
        ).set_xlabel("[ft]")
    force_ax.legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)


def plot_mode_shapes(documents: list[dict[str, Any]], path: Path, *, title: str) -> None:
    """The parallel robot's modes (the layout of fig 9.4), one panel per spine length."""
    _plot_spine_shapes(documents, path, title=title, robot="parallel")


def _plot_spine_shapes(
    documents: list[dict[str, Any]], path: Path, *, title: str, robot: str
) -> None:
    """The lateral displacement along the spine in the first two modes of ``robot``'s
    documents (``{robot}_hz``, ``{robot}_shapes``): pivot, the base body's line out to the
    cylinder top (θ1), and the endpoint (θ1e)."""
    fig = Figure(figsize=(4.0 * len(documents), 4.0), layout="constrained")
    axes = fig.subplots(1, len(documents), squeeze=False)[0]
    for ax, doc in zip(axes, documents, strict=True):
        r = doc["spine_length_m"]
        for k, (frequency, shape) in enumerate(
            zip(doc[f"{robot}_hz"][:2], doc[f"{robot}_shapes"][:2], strict=True)
        ):
            along = [0.0, 0.5 * r, r]
            lateral = [0.0, 0.5 * r * shape["theta1"], r * shape["theta1e"]]
            ax.plot(
                lateral, along, marker="os"[k], label=f"{robot} mode {k + 1}: {frequency:.2f} Hz"
            )
        ax.axvline(0.0, color="grey", linewidth=0.8)
        ax.set_title(f"R = {r:.3f} m")
        ax.set_xlabel("lateral displacement (scaled)")
        ax.set_ylabel("along the spine [m]")
        ax.legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)


def plot_loops(params: RobotParams, path: Path) -> None:
    """Bode magnitude and phase of the proportional and PD open loops (figs 6.3, 6.5)."""
    from sim.loop_analysis import open_loop  # python-control takes ~1 s to import

    omega = np.logspace(0, 4, 400)
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    mag_ax, phase_ax = fig.subplots(2, 1, sharex=True)
    for label, rate in (("proportional", False), ("PD", True)):
        response = open_loop(params, rate_feedback=rate)(1j * omega)
        mag_ax.loglog(omega, np.abs(response), label=label)
        phase_ax.semilogx(omega, np.degrees(np.unwrap(np.angle(response))), label=label)
    mag_ax.axhline(1.0, color="grey", linewidth=0.8)
    mag_ax.set_ylabel("|L/Lref| open loop")
    phase_ax.set_ylabel("phase [°]")
    phase_ax.set_xlabel("ω [rad/s]")
    mag_ax.legend()
    for ax in (mag_ax, phase_ax):
        ax.grid(visible=True, which="both", alpha=0.3)
    fig.suptitle(f"{params.name}: cable-length loop")
    fig.savefig(path, dpi=110)


def plot_step(response: StepResponse, path: Path, *, title: str) -> None:
    """Cable length against its command, and base and endpoint angles (figs 7.2–7.5)."""
    fig = Figure(figsize=(8.0, 6.0), layout="constrained")
    cable_ax, angle_ax, force_ax = fig.subplots(3, 1, sharex=True)
    cable_ax.plot(response.t_s, response.cable_length_m, label="L1")
    cable_ax.plot(response.t_s, response.cable_command_m, "--", label="L1 command")
    cable_ax.set_ylabel("cable [m]")
    angle_ax.plot(response.t_s, response.theta1_rad, label="θ1 (base)")
    angle_ax.plot(response.t_s, response.theta1e_rad, label="θ1e (endpoint)")
    angle_ax.set_ylabel("angle [rad]")
    force_ax.plot(response.t_s, response.spine_force_n, label="spine force")
    force_ax.set_ylabel("force [N]")
    force_ax.set_xlabel("time [s]")
    for ax in (cable_ax, angle_ax, force_ax):
        ax.grid(visible=True, alpha=0.3)
        ax.legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)


def _plane_geometry(
    spine_length_m: FloatArray, spine_angle_rad: FloatArray, base_angle_rad: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """For drawing in the base angle's vertical plane: the grid points (horizontal s, height z),
    (n, m, 2); the in-plane i_R and i_β as rows of (m, 2, 2); [i_R i_β] in the base frame,
    (n, m, 3, 2)."""
    grid = pose_grid(
        spine_length_m=spine_length_m,
        spine_angle_rad=spine_angle_rad,
        base_angle_rad=base_angle_rad,
    )
    r, beta = np.meshgrid(spine_length_m, spine_angle_rad, indexing="ij")
    centres = np.stack([r * np.sin(beta), r * np.cos(beta)], axis=-1)
    s, c = np.sin(spine_angle_rad), np.cos(spine_angle_rad)
    plane = np.stack([np.stack([s, c], axis=-1), np.stack([c, -s], axis=-1)], axis=-2)
    basis = np.stack([grid.frame["radial"], grid.frame["beta"]], axis=-1)
    return centres, plane, basis


def _in_plane_block(values: FloatArray, vectors: FloatArray, basis: FloatArray) -> FloatArray:
    """LC in the (i_R, i_β) basis, (n, m, 2, 2), from its eigen-decomposition."""
    lc = np.einsum("...ik,...k,...jk->...ij", vectors, values, vectors)
    block: FloatArray = np.einsum("...ia,...ij,...jb->...ab", basis, lc, basis)
    return block


def _scale_to_fit(
    curves: FloatArray, spine_length_m: FloatArray, spine_angle_rad: FloatArray
) -> float:
    """Metres per unit so that every curve ((n, m, k, 2) in (i_R, i_β) components) stays within
    45% of the grid spacing: along the spine, and across it at its own spine length."""
    limits = []
    if len(spine_length_m) > 1:
        limits.append(np.min(np.diff(spine_length_m)) / np.max(np.abs(curves[..., 0])))
    if len(spine_angle_rad) > 1:
        room = spine_length_m[:, np.newaxis] * np.min(np.diff(spine_angle_rad))
        limits.append(np.min(room / np.max(np.abs(curves[..., 1]), axis=-1)))
    if not limits:
        limits.append(spine_length_m.min() / np.max(np.abs(curves)))
    return 0.45 * float(min(limits))


def _draw_plane(ax: Any, spine_length_m: FloatArray, spine_angle_rad: FloatArray) -> None:
    ax.plot([0.0], [0.0], "k^", ms=7)
    top = float(spine_length_m.max())
    for beta in spine_angle_rad:
        ax.plot([0.0, top * math.sin(beta)], [0.0, top * math.cos(beta)], color="0.85", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("horizontal, along the base angle [m]")
    ax.set_ylabel("height z [m]")
    ax.grid(visible=True, alpha=0.2)


_CIRCLE = np.stack(
    [np.cos(np.linspace(0.0, 2.0 * math.pi, 121)), np.sin(np.linspace(0.0, 2.0 * math.pi, 121))],
    axis=-1,
)
"""Unit directions around the i_R–i_β plane, as (i_R, i_β) components."""


def plot_power_effectiveness(grid: EffectivenessMap, path: Path, *, title: str) -> None:
    """Fig 8.1: at each pose of the grid, drawn in the base angle's vertical plane, the link
    case's power effectiveness in every direction of the i_R–i_β plane (its ellipse) and the
    cable case's in ±i_R and ±i_β (dots); beside it the tangential effectiveness against spine
    length at three spine angles (link solid, cable dashed for +, dotted for −)."""
    fig = Figure(figsize=(13.0, 6.5), layout="constrained")
    layout = fig.add_gridspec(2, 2, width_ratios=(1.2, 1.0))
    map_ax = fig.add_subplot(layout[:, 0])
    beta_ax, alpha_ax = fig.add_subplot(layout[0, 1]), fig.add_subplot(layout[1, 1])
    lengths, angles = grid.spine_length_m, grid.spine_angle_rad
    centres, plane, basis = _plane_geometry(lengths, angles, grid.base_angle_rad)
    block = _in_plane_block(grid.axes.values, grid.axes.vectors, basis)
    reach = 1.0 / np.sqrt(np.einsum("ka,...ab,kb->...k", _CIRCLE, block, _CIRCLE))
    ellipses = reach[..., np.newaxis] * _CIRCLE  # (n, m, k, 2) in (i_R, i_β)
    units = {"+radial": (1.0, 0.0), "-radial": (-1.0, 0.0), "+beta": (0.0, 1.0)}
    units["-beta"] = (0.0, -1.0)
    dots = np.stack([grid.cable[k][..., np.newaxis] * np.array(u) for k, u in units.items()], -2)
    scale = _scale_to_fit(np.concatenate([ellipses, dots], axis=-2), lengths, angles)
    _draw_plane(map_ax, lengths, angles)
    for i in range(len(lengths)):
        for j in range(len(angles)):
            outline = centres[i, j] + scale * ellipses[i, j] @ plane[j]
            map_ax.plot(outline[:, 0], outline[:, 1], color="tab:blue", lw=0.9)
            points = centres[i, j] + scale * dots[i, j] @ plane[j]
            map_ax.plot(points[:, 0], points[:, 1], ".", color="tab:orange", ms=4)
    map_ax.plot([], [], color="tab:blue", label="link case, every direction (eq 8.7)")
    map_ax.plot([], [], ".", color="tab:orange", label="cable case, ±i_R and ±i_β (eq 8.9)")
    map_ax.legend(fontsize="small", loc="upper right")
    map_ax.set_title(
        f"power effectiveness, {scale:.3g} m per unit; cable case Ks/Km = "
        f"{grid.spine_constant_ratio:.3g}"
    )
    picks = sorted({0, len(angles) // 2, len(angles) - 1})
    for ax, name in ((beta_ax, "beta"), (alpha_ax, "alpha")):
        for j in picks:
            label = f"link, β = {math.degrees(angles[j]):.0f}°"
            (line,) = ax.plot(lengths, grid.link[f"+{name}"][:, j], label=label)
            for key, style in ((f"+{name}", "--"), (f"-{name}", ":")):
                ax.plot(lengths, grid.cable[key][:, j], style, color=line.get_color())
        ax.set_yscale("log")
        ax.set_xlabel("spine length R [m]")
        ax.set_ylabel("effectiveness")
        ax.grid(visible=True, which="both", alpha=0.3)
    beta_ax.set_title("i_β: link (solid), cable +i_β (dashed), −i_β (dotted)")
    alpha_ax.set_title("i_α: link (solid), cable +i_α (dashed), −i_α (dotted)")
    beta_ax.legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)


def plot_compliance(grid: ComplianceMap, path: Path, *, title: str) -> None:
    """Figs 8.2–8.3: at each pose, in the base angle's vertical plane, the relative endpoint
    deflection for a unit force turning through the i_R–i_β plane (the compliance ellipse,
    eq 8.17); beside it iβ (solid) and iα (dashed) relative compliance against spine length,
    and iβ relative stiffness against spine angle, relative to the first angle's."""
    fig = Figure(figsize=(13.0, 6.5), layout="constrained")
    layout = fig.add_gridspec(2, 2, width_ratios=(1.2, 1.0))
    map_ax = fig.add_subplot(layout[:, 0])
    length_ax, angle_ax = fig.add_subplot(layout[0, 1]), fig.add_subplot(layout[1, 1])
    lengths, angles = grid.spine_length_m, grid.spine_angle_rad
    centres, plane, basis = _plane_geometry(lengths, angles, grid.base_angle_rad)
    block = _in_plane_block(grid.axes.values, grid.axes.vectors, basis)
    ellipses = np.einsum("...ab,kb->...ka", block, _CIRCLE)  # δx·Ka for unit forces
    scale = _scale_to_fit(ellipses, lengths, angles)
    _draw_plane(map_ax, lengths, angles)
    for i in range(len(lengths)):
        for j in range(len(angles)):
            outline = centres[i, j] + scale * ellipses[i, j] @ plane[j]
            map_ax.plot(outline[:, 0], outline[:, 1], color="tab:green", lw=0.9)
    map_ax.set_title(f"relative compliance ellipses, {scale:.3g} m per unit")
    for j, beta in enumerate(angles):
        label = f"β = {math.degrees(beta):.0f}°"
        (line,) = length_ax.plot(lengths, grid.directional["beta"][:, j], label=label)
        length_ax.plot(lengths, grid.directional["alpha"][:, j], "--", color=line.get_color())
    length_ax.set_title("i_β (solid) and i_α (dashed) relative compliance")
    length_ax.set_xlabel("spine length R [m]")
    length_ax.set_ylabel("Ka·δx/F")
    length_ax.legend(fontsize="small", ncol=2)
    for i, r in enumerate(lengths):
        stiffness = 1.0 / grid.directional["beta"][i]
        angle_ax.plot(np.degrees(angles), stiffness / stiffness[0], label=f"R = {r:.2f} m")
    angle_ax.set_title(
        f"i_β relative stiffness F/(Ka·δx), over its value at β = {math.degrees(angles[0]):g}°"
    )
    angle_ax.set_xlabel("spine angle β [°]")
    angle_ax.set_ylabel("stiffness / first")
    angle_ax.set_ylim(bottom=0.0)
    angle_ax.legend(fontsize="small", ncol=2)
    for ax in (length_ax, angle_ax):
        ax.grid(visible=True, which="both", alpha=0.3)
    fig.suptitle(title)
    fig.savefig(path, dpi=110)


def plot_serial_mode_shapes(documents: list[dict[str, Any]], path: Path, *, title: str) -> None:
    """The equivalent serial robot's modes (the layout of fig 9.5), one panel per length."""
    _plot_spine_shapes(documents, path, title=title, robot="serial")


_CASE_STYLE = {
    ("parallel", False): ("-", "o"),
    ("parallel", True): ("-", "s"),
    ("serial", False): ("--", "^"),
    ("serial", True): ("--", "v"),
}


def plot_chapter10(
    nominal: list[LinearStep], sweeps: list[Sweep], path: Path, *, title: str
) -> None:
    """Chapter 10: the nominal steps (figs 10.6–10.8's traces, θ1e and θ1 over the step) and
    the endpoint and base magnitudes of the three studies (figs 10.9–10.11). Lines are dashed
    for the serial robot, markers tell the load: readable without colour."""
    fig = Figure(figsize=(13.0, 8.0), layout="constrained")
    grid = fig.subplots(2, 4)
    step_end, step_base = grid[0][0], grid[1][0]
    for step in nominal:
        loaded = step.load_kg > 0.0
        line, _ = _CASE_STYLE[(step.robot, loaded)]
        label = f"{step.robot}, {'loaded' if loaded else 'unloaded'}"
        step_end.plot(step.t_s, step.theta1e_rad / step.step_rad, line, label=label)
        step_base.plot(step.t_s, step.theta1_rad / step.step_rad, line, label=label)
    step_end.set_title(f"θ1e, R = {nominal[0].spine_length_m:.3f} m")
    step_base.set_title("θ1")
    for ax in (step_end, step_base):
        ax.set_xlabel("time [s]")
        ax.set_ylabel("angle / step")
        ax.grid(visible=True, alpha=0.3)
    step_end.legend(fontsize="small")
    names = {
        "spine_length_m": "spine length R [m]",
        "actuator_stiffness_scale": "Ka / nominal",
        "rod_stiffness_scale": "Kr / nominal",
    }
    for column, sweep in enumerate(sweeps, start=1):
        for row, table in enumerate((sweep.endpoint_magnitude, sweep.base_magnitude)):
            ax = grid[row][column]
            for (robot, loaded), series in table.items():
                line, marker = _CASE_STYLE[(robot, loaded)]
                ax.plot(
                    sweep.values,
                    series,
                    line,
                    marker=marker,
                    label=f"{robot}, {'loaded' if loaded else 'unloaded'}",
                )
            if sweep.parameter != "spine_length_m":
                ax.set_xscale("log")
            ax.set_xlabel(names[sweep.parameter])
            ax.set_ylabel(("endpoint" if row == 0 else "base") + " magnitude (of the step)")
            ax.set_ylim(bottom=0.0)
            ax.grid(visible=True, alpha=0.3)
    grid[0][1].legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)


def plot_frequency_responses(
    responses: list[FrequencyResponses], path: Path, *, title: str
) -> None:
    """Figs 10.4/10.5: force to actuator (open loop), reference to actuator (closed loop) and
    reference to endpoint angle, for each robot and load."""
    fig = Figure(figsize=(12.0, 4.2), layout="constrained")
    axes = fig.subplots(1, 3)
    for fr in responses:
        loaded = fr.load_kg > 0.0
        line, _ = _CASE_STYLE[(fr.robot, loaded)]
        label = f"{fr.robot}, {'loaded' if loaded else 'unloaded'}"
        for ax, magnitude in zip(
            axes,
            (fr.force_to_actuator, fr.reference_to_actuator, fr.reference_to_endpoint),
            strict=True,
        ):
            ax.loglog(fr.omega_rad_s, magnitude, line, label=label)
    axes[0].set_title("drum force → actuator (open loop)")
    axes[0].set_ylabel("|L1/F| [m/N], |θm/Γ| [rad/(N·m)]")
    axes[1].set_title("reference → actuator (closed loop)")
    axes[1].set_ylabel("|L/Lref|")
    axes[2].set_title("reference → endpoint angle θ1e")
    axes[2].set_ylabel("|θ1e/θref|")
    for ax in axes:
        ax.set_xlabel("ω [rad/s]")
        ax.grid(visible=True, which="both", alpha=0.3)
    axes[2].legend(fontsize="small")
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
