"""``spar bench``: simulation speed, measured on one core (see ``bench/README.md``).

``sim_realtime_factor`` is simulated seconds per wall second for the default model and step,
the robot following a chapter 7 circle with the passive spine (a new setpoint every 2 ms
control period), after a warm-up that loads the compiled kernel;
``sim_realtime_factor_with_telemetry`` adds one telemetry sample per period, as the console
takes them. The same run with numba's JIT disabled measures the interpreted reference path
(``sim_realtime_factor_interpreted``, telemetry included) in a subprocess, so the three can be
compared as ratios within one run.

With the console (``spar serve`` in its own process on loopback): ``teleop_latency_ms`` (p50,
p99) from a teleop WebSocket setpoint sent to the first 100 Hz telemetry sample whose setpoint
moved toward it, and ``loop_overrun_rate`` and ``loop_jitter_ms_p99`` with 20 telemetry clients
at 100 Hz each.

``link_round_trip_ms`` (p50, p99, per transport): a HEARTBEAT from the console's side of the
wire protocol to ``spar emulate`` in its own process, over TCP on loopback and over a
pseudo-terminal through pyserial at 921600 baud, to the HEARTBEAT it answers at its next 2 ms
tick; ``link_frame_loss`` counts the feedback frames missing from the sequence numbers, or
rejected by the decoder, over the same runs (no fault injection).
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
from websockets.sync.client import connect

from hardware_bridge.link import Link, handshake
from hardware_bridge.protocol import MessageType
from hardware_bridge.transports import open_stream
from server.auth import new_token
from server.child_process import spar_child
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


@contextlib.contextmanager
def _console_process() -> Iterator[tuple[str, str]]:
    """``spar serve`` in its own process on a free loopback port: (http base URL, token)."""
    token = new_token()
    with spar_child("serve", "--port", "0", "--token", token) as (_, url):
        yield url.split("/?")[0], token


def link_round_trip(url: str, *, pings: int = 500) -> dict[str, float]:
    """HEARTBEAT → HEARTBEAT round trips (ms) and the feedback frame loss on ``url``."""
    link = Link(open_stream(url))
    try:
        handshake(link, rate_hz=500, watchdog_ms=100, timeout_s=10.0)
        trips = []
        for _ in range(pings):
            sent = time.monotonic()
            link.send(MessageType.HEARTBEAT)
            link.wait_for(MessageType.HEARTBEAT, 1.0, after=sent)
            trips.append(1000.0 * (time.monotonic() - sent))
            time.sleep(0.003)
        lost = link.stats.lost + link.decoder.stats.dropped
        return {
            **_percentiles(trips),
            "frame_loss": lost / (link.stats.received + lost),
            "frames": float(link.stats.received),
        }
    finally:
        link.close()


def _percentiles(values: list[float]) -> dict[str, float]:
    data = np.asarray(values)
    return {"p50": float(np.percentile(data, 50)), "p99": float(np.percentile(data, 99))}


def teleop_latency_ms(base: str, token: str, *, moves: int = 200) -> dict[str, float]:
    """WebSocket setpoint sent → first 100 Hz telemetry sample whose setpoint reflects it."""
    ws_base = base.replace("http://", "ws://")
    latencies = []
    with (
        connect(f"{ws_base}/ws/teleop?token={token}&client=bench") as teleop,
        connect(f"{ws_base}/ws/telemetry?token={token}&rate_hz=100&fields=setpoint_m") as telemetry,
    ):
        teleop.send(json.dumps({"type": "lease", "action": "acquire"}))
        teleop.recv(timeout=10)
        for k in range(moves):
            target = [0.01 * (k % 2), 0.0, 1.5]
            time.sleep(0.15)  # the previous 1 cm move has come to rest
            with contextlib.suppress(TimeoutError):
                while True:  # drop what queued meanwhile: measure from a fresh sample
                    telemetry.recv(timeout=0)
            before = json.loads(telemetry.recv(timeout=10))["setpoint_m"]
            sent = time.perf_counter()
            teleop.send(json.dumps({"type": "setpoint", "position_m": target}))
            while True:
                sample = json.loads(telemetry.recv(timeout=10))
                moved = np.subtract(sample["setpoint_m"], before)
                if np.dot(moved, np.subtract(target, before)) > 0.0:
                    latencies.append(1000.0 * (time.perf_counter() - sent))
                    break
            teleop.recv(timeout=10)  # the ack
    return _percentiles(latencies)


def loop_under_load(
    base: str, token: str, *, clients: int = 20, seconds: float = 10.0
) -> dict[str, float]:
    """Overrun rate and p99 jitter of the loop with ``clients`` telemetry readers at 100 Hz."""
    ws_base = base.replace("http://", "ws://")
    stop = threading.Event()
    jitter: list[float] = []
    seen: list[tuple[int, int]] = []

    def reader(index: int) -> None:
        with connect(f"{ws_base}/ws/telemetry?token={token}&rate_hz=100") as ws:
            while not stop.is_set():
                sample = json.loads(ws.recv(timeout=10))
                if index == 0:
                    jitter.append(sample["loop_jitter_ms"])
                    seen.append((sample["seq"], sample["loop_overruns"]))

    threads = [threading.Thread(target=reader, args=(i,), daemon=True) for i in range(clients)]
    for thread in threads:
        thread.start()
    time.sleep(seconds)
    stop.set()
    for thread in threads:
        thread.join(timeout=10)
    ticks = seen[-1][0] - seen[0][0]
    overruns = seen[-1][1] - seen[0][1]
    return {
        "loop_overrun_rate": overruns / ticks if ticks else 0.0,
        "loop_jitter_ms_p99": float(np.percentile(jitter, 99)),
        "telemetry_clients": float(clients),
    }


def run_benchmarks(*, simulated_s: float = 20.0, console: bool = True) -> dict[str, Any]:
    """The benchmark report (one JSON document)."""
    compiled = realtime_factor(simulated_s, telemetry=False)
    with_telemetry = realtime_factor(simulated_s)
    interpreted = _interpreted_factor(min(simulated_s, 2.0))
    robot = SimulatedRobot()
    report: dict[str, Any] = {
        "sim_realtime_factor": compiled,
        "sim_realtime_factor_with_telemetry": with_telemetry,
        "sim_realtime_factor_interpreted": interpreted,
        "compiled_speedup": compiled / interpreted,
        "physics_step_s": robot.physics_step_s,
        "control_period_s": robot.control_period_s,
        "simulated_s": simulated_s,
        "cpu_count": os.cpu_count(),
    }
    if console:
        with _console_process() as (base, token):
            report["teleop_latency_ms"] = teleop_latency_ms(base, token)
            report.update(loop_under_load(base, token, seconds=min(simulated_s, 10.0)))
    report["link_round_trip_ms"] = {}
    report["link_frame_loss"] = {}
    for transport, args in (("tcp", ("--listen", "tcp://127.0.0.1:0")), ("pty", ("--pty",))):
        with spar_child("emulate", *args) as (_, address):
            url = address if transport == "tcp" else f"{address}?baud=921600"
            trips = link_round_trip(url)
        report["link_frame_loss"][transport] = trips.pop("frame_loss")
        report["link_round_trip_ms"][transport] = trips
    return report
