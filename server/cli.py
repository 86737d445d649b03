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
    kinematics_document,
    loop_document,
    modes_document,
    power_saving_document,
    render_kinematics,
    render_loop,
    render_modes,
    render_power_saving,
    render_statics,
    render_step,
    render_workspace,
    statics_document,
    step_document,
    workspace_document,
)
from server.config_file import ConfigError, load_robot_params
from sim.kinematics import KinematicsError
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

    power = topics.add_parser(
        "power-saving",
        parents=[common],
        help="minimum-force active spine vs 25 lbf passive spine on the chapter 7 paths",
        description="Mean winding loss of all drives (eqs 8.2–8.4) on each trajectory.",
    )
    power.add_argument("--load-kg", type=float, default=0.0, metavar="M", help="endpoint load")
    power.add_argument(
        "--trajectory", action="append", default=None, metavar="NAME", help="only these paths"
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


_TOPICS = {
    "kinematics": _run_kinematics,
    "statics": _run_statics,
    "workspace": _run_workspace,
    "modes": _run_modes,
    "loop": _run_loop,
    "step": _run_step,
    "power-saving": _run_power_saving,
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
