"""PNG figures of the analyses, drawn with matplotlib's non-interactive Agg backend."""

from __future__ import annotations

import math
from pathlib import Path

from matplotlib.figure import Figure

from sim.statics_map import StaticsMap
from sim.units import FOOT_M, LBF_N

__all__ = ["plot_statics_map"]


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
