"""``spar bench``: simulation speed, measured on one core (see ``bench/README.md``).

``sim_realtime_factor`` is simulated seconds per wall second for the default model and step,
the robot following a chapter 7 circle with the passive spine (a new setpoint every 2 ms
control period), after a warm-up that loads the compiled kernel;
``sim_realtime_factor_with_telemetry`` adds one telemetry sample per period, as the console
takes them. The same run with numba's JIT disabled measures the interpreted reference path
(``sim_realtime_factor_interpreted``, telemetry included) in a subprocess, so the three can be
compared as ratios within one run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from typing import Any

import numpy as np

from sim.robot import SimulatedRobot
from sim.trajectories import chapter7_trajectories

__all__ = ["realtime_factor", "run_benchmarks"]


def realtime_factor(simulated_s: float, *, telemetry: bool = True) -> float:
    """Simulated seconds per wall second following the chapter 7 circle, with a new setpoint
    every control period and (``telemetry``) one telemetry sample per period, as the console
    takes them."""
    circle = chapter7_trajectories()[0]
    robot = SimulatedRobot(endpoint_m=circle.positions_m[0])
    robot.step(0.2)  # warm-up: compiled kernels loaded, caches filled
    steps = round(simulated_s / robot.control_period_s)
    times = (np.arange(steps) * robot.control_period_s) % circle.duration_s
    setpoints = circle.position_m(times)
    began = time.perf_counter()
    for setpoint in setpoints:
        robot.set_endpoint_setpoint(setpoint)
        robot.step()
        if telemetry:
            robot.sample()
    return steps * robot.control_period_s / (time.perf_counter() - began)


def _interpreted_factor(simulated_s: float) -> float:
    code = (
        "import json; from server.bench import realtime_factor; "
        f"print(json.dumps(realtime_factor({simulated_s!r})))"
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
        check=True,
    )
    return float(json.loads(done.stdout))


def run_benchmarks(*, simulated_s: float = 20.0) -> dict[str, Any]:
    """The benchmark report (one JSON document)."""
    compiled = realtime_factor(simulated_s, telemetry=False)
    with_telemetry = realtime_factor(simulated_s)
    interpreted = _interpreted_factor(min(simulated_s, 2.0))
    robot = SimulatedRobot()
    return {
        "sim_realtime_factor": compiled,
        "sim_realtime_factor_with_telemetry": with_telemetry,
        "sim_realtime_factor_interpreted": interpreted,
        "compiled_speedup": compiled / interpreted,
        "physics_step_s": robot.physics_step_s,
        "control_period_s": robot.control_period_s,
        "simulated_s": simulated_s,
        "cpu_count": os.cpu_count(),
    }
