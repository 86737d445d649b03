"""PNG figures of the analyses, drawn with matplotlib's non-interactive Agg backend."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure

from sim.params import RobotParams
from sim.statics_map import StaticsMap
from sim.units import FOOT_M, LBF_N

if TYPE_CHECKING:
    from sim.step_response import StepResponse

__all__ = ["plot_loops", "plot_mode_shapes", "plot_statics_map", "plot_step"]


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
    """The lateral displacement along the spine in each mode (the layout of fig 9.4): pivot,
    the base body's line out to the cylinder top, and the endpoint."""
    fig = Figure(figsize=(4.0 * len(documents), 4.0), layout="constrained")
    axes = fig.subplots(1, len(documents), squeeze=False)[0]
    for ax, doc in zip(axes, documents, strict=True):
        r = doc["spine_length_m"]
        for frequency, shape in zip(
            doc["parallel_hz"][:2], doc["parallel_shapes"][:2], strict=True
        ):
            base, end = shape["theta1"], shape["theta1e"]
            along = [0.0, 0.5 * r, r]
            lateral = [0.0, 0.5 * r * base, r * end]
            ax.plot(lateral, along, marker="o", label=f"{frequency:.2f} Hz")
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
