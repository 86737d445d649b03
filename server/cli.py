"""The ``spar`` command line.

``spar analyze TOPIC`` runs one of the thesis' analyses for the loaded robot (the ``thesis``
preset unless ``--config FILE`` or ``--set KEY=VALUE`` change it) and prints a small table, or
with ``--json`` one JSON document on stdout. An error is one line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from server.analyses import (
    chapter10_document,
    compliance_document,
    kinematics_document,
    loop_document,
    modes_document,
    power_document,
    power_saving_document,
    render_chapter10,
    render_compliance,
    render_kinematics,
    render_loop,
    render_modes,
    render_power,
    render_power_saving,
    render_serial_modes,
    render_statics,
    render_step,
    render_workspace,
    serial_modes_document,
    statics_document,
    step_document,
    workspace_document,
)
from server.config_file import ConfigError, load_robot_params
from sim.effectiveness import SPINE_CONSTANT_RATIO, THREE_MOTOR_SPINE_RATIO
from sim.kinematics import FloatArray, KinematicsError
from sim.params import ParameterError, RobotParams
from sim.statics import LoadCase
from sim.units import foot, inch

__all__ = ["main"]

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


class _UserError(Exception):
    """An input the analyses refuse; printed as one line."""


def _robot_options() -> _Parser:
    common = _Parser(add_help=False)
    common.add_argument(
        "--config", type=Path, metavar="FILE", help="TOML file overriding the thesis preset"
    )
    common.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one parameter, e.g. geometry.base_radius_m=0.3 (repeatable)",
    )
    common.add_argument("--json", action="store_true", help="print one JSON document")
    return common


def _load_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--load-kg", type=float, default=0.0, metavar="M", help="endpoint load mass"
    )
    parser.add_argument(
        "--spine-force-n",
        type=float,
        metavar="F",
        help="spine force (default: the minimum that keeps every cable taut, eq 4.5)",
    )
    parser.add_argument("--no-gravity", action="store_true", help="weightless (space) case")
    parser.add_argument("--no-counterbalance", action="store_true", help="remove the counterweight")


def _figure8_grid_options(parser: argparse.ArgumentParser) -> None:
    """The spine length × spine angle grid of figs 8.1–8.3."""
    parser.add_argument(
        "--spine-length-m",
        nargs=2,
        type=float,
        default=(inch(20.0), inch(80.0)),
        metavar=("MIN", "MAX"),
        help="spine length range (default 20–80 in, as figs 8.1–8.3)",
    )
    parser.add_argument(
        "--lengths", type=int, default=7, metavar="N", help="spine lengths on the grid (7)"
    )
    parser.add_argument(
        "--angles", type=int, default=7, metavar="N", help="spine angles, 0 to the limit (7)"
    )
    parser.add_argument(
        "--base-angle-rad",
        type=float,
        default=0.0,
        metavar="A",
        help="base angle of the grid's vertical plane (default 0, as the figures)",
    )
    parser.add_argument("--plot", type=Path, metavar="FILE.png", help="write a figure")


def build_parser() -> argparse.ArgumentParser:
    """The ``spar`` argument parser."""
    parser = _Parser(
        prog="spar",
        description="Spar: console and simulator for a parallel cable-controlled manipulator.",
    )
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    analyze = commands.add_parser(
        "analyze", help="run one of the thesis' analyses", description="Run a thesis analysis."
    )
    topics = analyze.add_subparsers(dest="topic", required=True, parser_class=_Parser)
    common = _robot_options()

    kinematics = topics.add_parser(
        "kinematics",
        parents=[common],
        help="joint ↔ endpoint ↔ cable lengths, workspace membership (ch 3)",
        description="The pose from one entry point: endpoint, joint or cable lengths (SI).",
    )
    entry = kinematics.add_mutually_exclusive_group(required=True)
    entry.add_argument("--endpoint", nargs=3, type=float, metavar=("X", "Y", "Z"), help="m")
    entry.add_argument(
        "--joint", nargs=3, type=float, metavar=("R", "THETA1", "THETA2"), help="m rad rad"
    )
    entry.add_argument("--cables", nargs=3, type=float, metavar=("L1", "L2", "L3"), help="m")

    statics = topics.add_parser(
        "statics",
        parents=[common],
        help="cable tensions, minimum spine force, maximum load (ch 4)",
        description="Statics at one endpoint position (SI; tension positive when pulling).",
    )
    statics.add_argument(
        "--endpoint", nargs=3, type=float, required=True, metavar=("X", "Y", "Z"), help="m"
    )
    statics.add_argument(
        "--force-n",
        nargs=3,
        type=float,
        default=(0.0, 0.0, 0.0),
        metavar=("FX", "FY", "FZ"),
        help="force the environment applies to the endpoint, base frame, N",
    )
    _load_options(statics)

    workspace = topics.add_parser(
        "workspace",
        parents=[common],
        help="worst-case tension and spine force over the workspace (figs 4.2–4.6)",
        description="Max cable tension and min spine force over spine length × spine angle.",
    )
    _load_options(workspace)
    workspace.add_argument(
        "--spine-length-m",
        nargs=2,
        type=float,
        default=(foot(2.0), foot(8.0)),
        metavar=("MIN", "MAX"),
        help="spine length range (default 2–8 ft, as chapter 4)",
    )
    workspace.add_argument(
        "--lengths", type=int, default=13, metavar="N", help="spine lengths on the grid"
    )
    workspace.add_argument(
        "--angles", type=int, default=7, metavar="N", help="spine angles, 0 to the limit"
    )
    workspace.add_argument("--plot", type=Path, metavar="FILE.png", help="write a figure")

    modes = topics.add_parser(
        "modes",
        parents=[common],
        help="closed-loop modes and shapes of the flexible robot (eq 9.13, Table 9.2)",
        description="Modal frequencies, damping and shapes at the vertical (SI).",
    )
    modes.add_argument(
        "--spine-length-m",
        nargs="+",
        type=float,
        default=[inch(60.0), inch(70.0), inch(80.0)],
        metavar="R",
        help="spine lengths (default 60, 70, 80 in as Table 9.2)",
    )
    modes.add_argument("--load-kg", type=float, default=0.0, metavar="M", help="endpoint load")
    modes.add_argument("--plot", type=Path, metavar="FILE.png", help="write the mode shapes")

    serial_modes = topics.add_parser(
        "serial-modes",
        parents=[common],
        help="modes of the equivalent serial robot (Appendix 9.4, eq 9.15, Table 9.3)",
        description="The serial robot's closed-loop modes and shapes beside the parallel's (SI).",
    )
    serial_modes.add_argument(
        "--spine-length-m",
        nargs="+",
        type=float,
        default=[inch(60.0), inch(70.0), inch(80.0)],
        metavar="R",
        help="spine lengths (default 60, 70, 80 in as Table 9.3)",
    )
    serial_modes.add_argument(
        "--load-kg", type=float, default=0.0, metavar="M", help="endpoint load"
    )
    serial_modes.add_argument("--plot", type=Path, metavar="FILE.png", help="write the shapes")

    chapter10 = topics.add_parser(
        "chapter10",
        parents=[common],
        help="parallel against serial: steps, Ka/Kr/length studies, frequency responses "
        "(figs 10.4–10.11)",
        description="Chapter 10's comparison on the linear models: 1 in cable steps through "
        "the prefilter, unloaded and with 2 lbm.",
    )
    chapter10.add_argument(
        "--plot", type=Path, metavar="FILE.png", help="write the steps and studies"
    )
    chapter10.add_argument(
        "--frequency-plot", type=Path, metavar="FILE.png", help="write figs 10.4/10.5"
    )

    loop = topics.add_parser(
        "loop",
        parents=[common],
        help="cable-loop analysis: proportional and PD (figs 6.3, 6.5, 6.6)",
        description="Poles, crossover and phase margin of one cable-length loop.",
    )
    loop.add_argument("--plot", type=Path, metavar="FILE.png", help="write the Bode plots")

    step = topics.add_parser(
        "step",
        parents=[common],
        help="step response on the nonlinear simulated robot (figs 7.2–7.7)",
        description="A 1 in cable step from the vertical, through the prefilter.",
    )
    step.add_argument("--axis", choices=("x", "z"), default="x", help="Xe or Ze step")
    step.add_argument(
        "--spine-length-m", type=float, default=inch(70.0), metavar="R", help="spine length"
    )
    step.add_argument("--load-kg", type=float, default=0.0, metavar="M", help="endpoint load")
    step.add_argument("--spine", choices=("passive", "active"), default="passive")
    step.add_argument(
        "--spine-force-n", type=float, default=None, metavar="F", help="active spine force"
    )
    step.add_argument(
        "--proportional", action="store_true", help="proportional-only cable loops (no tach)"
    )
    step.add_argument("--duration-s", type=float, default=2.0, metavar="T")
    step.add_argument("--plot", type=Path, metavar="FILE.png", help="write the time series")

    saving = topics.add_parser(
        "power-saving",
        parents=[common],
        help="minimum-force active spine vs 25 lbf passive spine on the chapter 7 paths",
        description="Mean winding loss of all drives (eqs 8.2–8.4) on each trajectory.",
    )
    saving.add_argument("--load-kg", type=float, default=0.0, metavar="M", help="endpoint load")
    saving.add_argument(
        "--trajectory", action="append", default=None, metavar="NAME", help="only these paths"
    )

    power = topics.add_parser(
        "power",
        parents=[common],
        help="power effectiveness of the link and cable cases over the workspace (fig 8.1)",
        description="Force per √W of winding loss over the best the winches could do (eqs "
        "8.7, 8.9), link case and minimum-force active spine, zero gravity; eq 8.12's ratio.",
    )
    _figure8_grid_options(power)
    power.add_argument(
        "--spine-constant-ratio",
        type=float,
        default=SPINE_CONSTANT_RATIO,
        metavar="K",
        help=f"Ks/Km of eq 8.9 (default {SPINE_CONSTANT_RATIO:g}, the thesis'; eq 8.12's "
        f"three-motor spine is {THREE_MOTOR_SPINE_RATIO:.4g})",
    )

    compliance = topics.add_parser(
        "compliance",
        parents=[common],
        help="relative endpoint compliance over the workspace (eq 8.17, figs 8.2–8.3)",
        description="Ka·deflection/force along i_R, i_β, i_α and LC's principal values.",
    )
    _figure8_grid_options(compliance)

    report = commands.add_parser(
        "report",
        parents=[common],
        help="re-run every thesis analysis into one HTML page, each beside the thesis' value",
        description="Write DIR/index.html (and its PNG figures): every analysis of the thesis "
        "for the loaded robot, each result marked matched or not against the thesis. Progress "
        "goes to stderr; stdout gets one line (with --json, one summary document). Exit code 1 "
        "if an analysis failed (the page says which).",
    )
    report.add_argument(
        "--out", type=Path, required=True, metavar="DIR", help="directory (created if missing)"
    )

    serve = commands.add_parser(
        "serve",
        parents=[common],
        help="the console: robot loop, REST, WebSockets (the main job)",
        description="Run the console with the simulated robot on http://127.0.0.1:8000.",
    )
    serve.add_argument("--host", default="127.0.0.1", help="bind address (default loopback)")
    serve.add_argument("--port", type=int, default=8000, help="TCP port (0: any free port)")
    serve.add_argument("--token", default=None, help="access token (default: $SPAR_TOKEN or new)")
    serve.add_argument(
        "--robot", default="sim", help="sim, tcp://HOST:PORT or serial:///dev/X?baud=N"
    )
    serve.add_argument("--tick-hz", type=float, default=500.0, help="robot loop rate")
    serve.add_argument(
        "--recordings-dir", type=Path, default=Path("recordings"), help="where MCAP files go"
    )

    emulate = commands.add_parser(
        "emulate",
        parents=[common],
        help="a robot controller that speaks the wire protocol, running the simulated robot",
        description="Serve the wire protocol (docs/protocol.md) with the simulated robot.",
    )
    emulate.add_argument("--listen", default="tcp://127.0.0.1:7001", metavar="tcp://HOST:PORT")
    emulate.add_argument(
        "--pty", action="store_true", help="serve on a pseudo-terminal and print its device"
    )
    faults = emulate.add_argument_group("fault injection")
    faults.add_argument("--drop", type=float, default=0.0, metavar="F", help="frames lost, 0–1")
    faults.add_argument("--corrupt", type=float, default=0.0, metavar="F", help="frames corrupted")
    faults.add_argument("--latency-ms", type=float, default=0.0, metavar="MS")
    faults.add_argument("--jitter-ms", type=float, default=0.0, metavar="MS")
    faults.add_argument("--silent-after-s", type=float, default=None, metavar="S")
    faults.add_argument("--freeze-sensor-after-s", type=float, default=None, metavar="S")
    faults.add_argument("--motor-fault-after-s", type=float, default=None, metavar="S")

    capture = commands.add_parser(
        "capture",
        help="record the telemetry WebSocket of a running console to MCAP or CSV",
        description="Capture telemetry from the console at URL (the one spar serve prints).",
    )
    capture.add_argument("url", help="the console's URL with ?token=")
    capture.add_argument("-o", "--output", type=Path, required=True, metavar="FILE")
    capture.add_argument("--seconds", type=float, default=10.0, metavar="N")
    capture.add_argument(
        "--rate-hz", type=float, default=None, metavar="HZ", help="default: every tick"
    )

    bench = commands.add_parser(
        "bench", help="the benchmarks", description="Measure simulation speed (one core)."
    )
    bench.add_argument("--json", action="store_true", help="print one JSON document")
    bench.add_argument(
        "--seconds", type=float, default=20.0, metavar="S", help="simulated seconds per run"
    )
    bench.add_argument(
        "--no-console", action="store_true", help="only the simulator, not the console"
    )
    return parser


def _load_case(args: argparse.Namespace) -> LoadCase:
    if args.load_kg < 0.0 or not math.isfinite(args.load_kg):
        raise _UserError(f"--load-kg {args.load_kg:g}: the load mass must be ≥ 0 kg")
    if args.spine_force_n is not None and not math.isfinite(args.spine_force_n):
        raise _UserError("--spine-force-n must be a finite number of newtons")
    gravity = not args.no_gravity
    force = getattr(args, "force_n", (0.0, 0.0, 0.0))
    if not all(math.isfinite(f) for f in force):
        raise _UserError("--force-n components must be finite numbers of newtons")
    return LoadCase(
        load_mass_kg=args.load_kg,
        external_force_n=(float(force[0]), float(force[1]), float(force[2])),
        spine_gravity=gravity,
        load_gravity=gravity,
        counterbalance=gravity and not args.no_counterbalance,
    )


def _finite_point(values: Sequence[float], option: str) -> list[float]:
    if not all(math.isfinite(v) for v in values):
        raise _UserError(f"{option} values must be finite numbers")
    return [float(v) for v in values]


def _run_kinematics(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    if args.endpoint is not None:
        document = kinematics_document(
            params, endpoint_m=_finite_point(args.endpoint, "--endpoint")
        )
    elif args.joint is not None:
        joint = _finite_point(args.joint, "--joint")
        if joint[0] <= 0.0:
            raise _UserError(f"--joint R = {joint[0]:g}: the spine length must be > 0 m")
        document = kinematics_document(params, joint=joint)
    else:
        cables = _finite_point(args.cables, "--cables")
        if min(cables) <= 0.0:
            raise _UserError("--cables lengths must be > 0 m")
        document = kinematics_document(params, cable_lengths_m=cables)
    return document, render_kinematics(document)


def _run_statics(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    endpoint = _finite_point(args.endpoint, "--endpoint")
    if endpoint[2] <= 0.0:
        raise _UserError(
            f"--endpoint z = {endpoint[2]:g}: the endpoint must be above the base plane"
        )
    document = statics_document(
        params, endpoint, _load_case(args), spine_force_n=args.spine_force_n
    )
    return document, render_statics(document)


def _run_workspace(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    low, high = args.spine_length_m
    if not (0.0 < low < high) or not math.isfinite(high):
        raise _UserError("--spine-length-m needs 0 < MIN < MAX")
    if not (2 <= args.lengths <= 200 and 2 <= args.angles <= 200):
        raise _UserError("--lengths and --angles must each be between 2 and 200")
    case = _load_case(args)
    document, grid = workspace_document(
        params,
        case,
        spine_length_m=np.linspace(low, high, args.lengths),
        spine_angle_rad=np.linspace(0.0, params.geometry.spine_angle_max_rad, args.angles),
        spine_force_n=args.spine_force_n,
    )
    if args.plot is not None:
        from server.plots import plot_statics_map  # matplotlib only when a plot is asked for

        load = f"{case.load_mass_kg:g} kg load" if case.load_mass_kg else "unloaded"
        balance = "counterbalanced" if case.counterbalance else "no counterbalance"
        gravity = "" if document["gravity"] else ", zero gravity"
        plot_statics_map(grid, args.plot, title=f"{params.name}: {load}, {balance}{gravity}")
    return document, render_workspace(document)


def _checked_lengths(values: Sequence[float], params: RobotParams) -> list[float]:
    lengths = [float(v) for v in values]
    geo = params.geometry
    for length in lengths:
        if not (geo.spine_length_min_m <= length <= geo.spine_length_max_m):
            raise _UserError(
                f"--spine-length-m {length:g}: the spine reaches {geo.spine_length_min_m:.4g} "
                f"to {geo.spine_length_max_m:.4g} m"
            )
    return lengths


def _checked_load(load_kg: float) -> float:
    if not (0.0 <= load_kg <= 10.0) or not math.isfinite(load_kg):
        raise _UserError(f"--load-kg {load_kg:g}: accepted 0 to 10 kg")
    return float(load_kg)


def _run_modes(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    lengths = _checked_lengths(args.spine_length_m, params)
    documents = modes_document(params, lengths, load_kg=_checked_load(args.load_kg))
    if args.plot is not None:
        from server.plots import plot_mode_shapes

        plot_mode_shapes(documents, args.plot, title=f"{params.name}: closed-loop modes")
    return documents, render_modes(documents)


def _run_serial_modes(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    lengths = _checked_lengths(args.spine_length_m, params)
    documents = serial_modes_document(params, lengths, load_kg=_checked_load(args.load_kg))
    if args.plot is not None:
        from server.plots import plot_serial_mode_shapes

        plot_serial_mode_shapes(
            documents, args.plot, title=f"{params.name}: equivalent serial robot's modes"
        )
    return documents, render_serial_modes(documents)


def _run_chapter10(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    from sim.chapter10 import (
        LOADED_KG,
        Robot,
        chapter10_sweeps,
        frequency_responses,
        linear_step,
    )

    robots: tuple[Robot, ...] = ("parallel", "serial")
    cases = [(robot, load) for robot in robots for load in (0.0, LOADED_KG)]
    nominal = [linear_step(params, robot=robot, load_kg=load) for robot, load in cases]
    sweeps = chapter10_sweeps(params)
    frequency = [frequency_responses(params, robot=robot, load_kg=load) for robot, load in cases]
    if args.plot is not None:
        from server.plots import plot_chapter10

        plot_chapter10(nominal, sweeps, args.plot, title=f"{params.name}: parallel vs serial")
    if args.frequency_plot is not None:
        from server.plots import plot_frequency_responses

        plot_frequency_responses(
            frequency, args.frequency_plot, title=f"{params.name}: frequency responses at 70 in"
        )
    document = chapter10_document(nominal, sweeps, frequency)
    return document, render_chapter10(document)


def _run_loop(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    document = loop_document(params)
    if args.plot is not None:
        from server.plots import plot_loops

        plot_loops(params, args.plot)
    return document, render_loop(document)


def _run_step(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    from sim.robot import RobotSettings
    from sim.step_response import step_response

    (length,) = _checked_lengths([args.spine_length_m], params)
    load = _checked_load(args.load_kg)
    if not (0.1 <= args.duration_s <= 30.0):
        raise _UserError("--duration-s: accepted 0.1 to 30 s")
    changes: dict[str, Any] = {
        "spine_mode": args.spine,
        "load_kg": load,
        "rate_feedback": not args.proportional,
    }
    if args.spine_force_n is not None:
        changes["spine_force_n"] = args.spine_force_n
    settings = RobotSettings(**changes).validated(params)
    response = step_response(
        params,
        axis=args.axis,
        spine_length_m=length,
        settings=settings,
        duration_s=args.duration_s,
    )
    document = step_document(response, load_kg=load, spine=args.spine)
    if args.plot is not None:
        from server.plots import plot_step

        plot_step(response, args.plot, title=f"{params.name}: {args.axis} step")
    return document, render_step(document)


def _run_power_saving(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    from sim.power import power_saving
    from sim.trajectories import chapter7_trajectories

    trajectories = chapter7_trajectories()
    if args.trajectory:
        known = {t.name: t for t in trajectories}
        unknown = [name for name in args.trajectory if name not in known]
        if unknown:
            raise _UserError(f"unknown trajectory {unknown[0]!r}: available {', '.join(known)}")
        trajectories = [known[name] for name in args.trajectory]
    load = _checked_load(args.load_kg)
    document = power_saving_document(power_saving(params, trajectories, load_kg=load), load_kg=load)
    return document, render_power_saving(document)


def _figure8_grid(
    params: RobotParams, args: argparse.Namespace
) -> tuple[FloatArray, FloatArray, float]:
    low, high = args.spine_length_m
    if not (0.0 < low < high) or not math.isfinite(high):
        raise _UserError("--spine-length-m needs 0 < MIN < MAX")
    if not (2 <= args.lengths <= 200 and 2 <= args.angles <= 200):
        raise _UserError("--lengths and --angles must each be between 2 and 200")
    if not math.isfinite(args.base_angle_rad):
        raise _UserError("--base-angle-rad must be a finite number of radians")
    lengths = np.linspace(low, high, args.lengths)
    angles = np.linspace(0.0, params.geometry.spine_angle_max_rad, args.angles)
    return lengths, angles, float(args.base_angle_rad)


def _run_power(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    lengths, angles, base = _figure8_grid(params, args)
    ratio = args.spine_constant_ratio
    if not (ratio > 0.0 and math.isfinite(ratio)):
        raise _UserError(f"--spine-constant-ratio {ratio:g}: Ks/Km must be > 0")
    document, grid = power_document(
        params,
        spine_length_m=lengths,
        spine_angle_rad=angles,
        base_angle_rad=base,
        spine_constant_ratio=ratio,
    )
    if args.plot is not None:
        from server.plots import plot_power_effectiveness

        plot_power_effectiveness(grid, args.plot, title=f"{params.name}: power effectiveness")
    return document, render_power(document)


def _run_compliance(params: RobotParams, args: argparse.Namespace) -> tuple[Any, str]:
    lengths, angles, base = _figure8_grid(params, args)
    document, grid = compliance_document(
        params, spine_length_m=lengths, spine_angle_rad=angles, base_angle_rad=base
    )
    if args.plot is not None:
        from server.plots import plot_compliance

        plot_compliance(grid, args.plot, title=f"{params.name}: relative endpoint compliance")
    return document, render_compliance(document)


_TOPICS = {
    "kinematics": _run_kinematics,
    "statics": _run_statics,
    "workspace": _run_workspace,
    "modes": _run_modes,
    "serial-modes": _run_serial_modes,
    "chapter10": _run_chapter10,
    "loop": _run_loop,
    "step": _run_step,
    "power-saving": _run_power_saving,
    "power": _run_power,
    "compliance": _run_compliance,
}


def _serve(args: argparse.Namespace) -> int:
    """``spar serve``: validate, then run uvicorn until interrupted."""
    import os

    from server.serve import ServeError, serve

    try:
        params = load_robot_params(args.config, args.set)
        return serve(
            params,
            host=args.host,
            port=args.port,
            token=args.token or os.environ.get("SPAR_TOKEN"),
            robot=args.robot,
            tick_hz=args.tick_hz,
            recordings_dir=args.recordings_dir,
        )
    except (ServeError, ConfigError, ParameterError) as exc:
        print(f"spar: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


def _report(args: argparse.Namespace) -> int:
    """``spar report``: run the report's sections (progress on stderr), print where it is."""
    from server.config_file import load_robot_config
    from server.report import write_report

    out: Path = args.out
    if out.exists() and not out.is_dir():
        print(
            f"spar: error: --out {out}: is a file, not a directory (give a directory; it is "
            "created if missing)",
            file=sys.stderr,
        )
        return EXIT_USAGE
    try:
        config = load_robot_config(args.config, args.set)
        report = write_report(config, out, progress=True)
    except (ConfigError, ParameterError, OSError) as exc:
        print(f"spar: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    for title in report.failed:
        print(f"spar: report section {title!r} failed; the page says why", file=sys.stderr)
    checks = report.checks
    if args.json:
        summary = {
            "index": str(report.index),
            "checks": len(checks),
            "matched": sum(c.matched for c in checks),
            "not_matched": [c.statement for c in checks if not c.matched],
            "failed_sections": report.failed,
            "runtime_s": report.runtime_s,
        }
        print(json.dumps(summary, allow_nan=False))
    else:
        print(f"Spar report: {report.index}")
    return 1 if report.failed else 0


def _emulate(args: argparse.Namespace) -> int:
    """``spar emulate``: run the controller emulator until interrupted."""
    import contextlib
    import time
    import urllib.parse

    from hardware_bridge.emulator import Emulator, FaultInjection

    where = urllib.parse.urlsplit(args.listen)
    if not args.pty and (where.scheme != "tcp" or where.hostname is None or where.port is None):
        print(f"spar: error: --listen {args.listen!r}: expected tcp://HOST:PORT", file=sys.stderr)
        return EXIT_USAGE
    if not (0.0 <= args.drop <= 1.0 and 0.0 <= args.corrupt <= 1.0):
        print("spar: error: --drop and --corrupt are fractions from 0 to 1", file=sys.stderr)
        return EXIT_USAGE
    injected = FaultInjection(
        drop=args.drop,
        corrupt=args.corrupt,
        latency_s=args.latency_ms / 1000.0,
        jitter_s=args.jitter_ms / 1000.0,
        silent_after_s=args.silent_after_s,
        freeze_sensor_after_s=args.freeze_sensor_after_s,
        motor_fault_after_s=args.motor_fault_after_s,
    )
    try:
        params = load_robot_params(args.config, args.set)
        if args.pty:
            emulator = Emulator(pty=True, params=params, faults=injected).start()
            address = f"serial://{emulator.device}"
        else:
            assert where.hostname is not None
            assert where.port is not None
            emulator = Emulator(
                host=where.hostname, port=where.port, params=params, faults=injected
            ).start()
            address = f"tcp://{where.hostname}:{emulator.port}"
    except (ConfigError, ParameterError, OSError) as exc:
        print(f"spar: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    print(f"Spar controller emulator: {address}", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        while True:
            time.sleep(1.0)
    emulator.stop()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``spar`` with ``argv`` (default: the process arguments); return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "bench":
        from server.bench import run_benchmarks

        if not (0.5 <= args.seconds <= 600.0):
            print("spar: error: --seconds: accepted 0.5 to 600", file=sys.stderr)
            return EXIT_USAGE
        report = run_benchmarks(simulated_s=args.seconds, console=not args.no_console)
        print(
            json.dumps(report) if args.json else "\n".join(f"{k}: {v}" for k, v in report.items())
        )
        return 0
    if args.command == "serve":
        return _serve(args)
    if args.command == "report":
        return _report(args)
    if args.command == "emulate":
        return _emulate(args)
    if args.command == "capture":
        from server.capture import CaptureError, capture

        if not (0.0 < args.seconds <= 3600.0):
            print("spar: error: --seconds: accepted 0 to 3600", file=sys.stderr)
            return EXIT_USAGE
        try:
            result = capture(args.url, args.output, seconds=args.seconds, rate_hz=args.rate_hz)
        except CaptureError as exc:
            print(f"spar: error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        print(f"{result['samples']} samples ({result['missed']} missed) → {result['file']}")
        return 0
    try:
        params = load_robot_params(args.config, args.set)
        document, table = _TOPICS[args.topic](params, args)
    except (_UserError, ConfigError, ParameterError, KinematicsError, OSError) as exc:
        print(f"spar: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    print(json.dumps(document, allow_nan=False) if args.json else table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
