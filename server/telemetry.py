"""Telemetry: the typed sample, and the ring buffer the robot loop writes one sample per tick.

The loop is the only writer; readers (WebSocket senders, REST, the recorder, the scene) take
from the ring at their own pace, so no reader can make the loop wait, and a reader that falls
behind gets the newest samples and the count of those it missed.
"""

from __future__ import annotations

import collections
import threading
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["TelemetryRing", "TelemetrySample"]

Vec3 = list[float]


class TelemetrySample(BaseModel):
    """One robot-loop tick (SI units). The schema served at ``/api/schema/telemetry``."""

    model_config = ConfigDict(extra="forbid", title="spar.TelemetrySample")

    seq: int = Field(description="Tick counter; increases by one per loop tick")
    t_s: float = Field(description="Robot time since the console started, s")
    mode: str = Field(description="idle | teleop | trajectory | estopped | fault")
    setpoint_m: Vec3 = Field(description="The commanded endpoint after the safety gate, m")
    reference_m: Vec3 = Field(description="The commanded endpoint after the prefilter, m")
    endpoint_m: Vec3
    endpoint_error_m: float
    endpoint_error_vec_m: Vec3
    cable_length_cmd_m: Vec3
    cable_length_m: Vec3
    cable_speed_m_s: Vec3
    cable_tension_n: Vec3
    cable_slack: list[bool]
    motor_current_a: Vec3
    motor_voltage_v: Vec3
    motor_temp_c: Vec3
    spine_motor_current_a: float
    spine_motor_temp_c: float
    spine_mode: str
    spine_force_cmd_n: float
    spine_force_n: float
    spine_length_m: float
    theta1_rad: float
    theta2_rad: float
    theta1e_rad: float
    theta2e_rad: float
    motor_power_w: float
    spine_power_w: float
    power_w: float
    current_limited: list[bool]
    voltage_saturated: list[bool]
    warnings: list[str]
    faults: list[str]
    estop: bool
    estop_reason: str | None
    lease_holder: str | None
    loop_period_ms: float = Field(description="Time since the previous tick started, ms")
    loop_jitter_ms: float = Field(description="|period − nominal period|, ms")
    loop_compute_ms: float = Field(description="Time the tick itself took, ms")
    loop_overruns: int = Field(description="Ticks that took longer than the period, so far")
    gate_clamped: bool = Field(description="The gate limited this tick's setpoint motion")
    gate_reason: str | None = Field(description="Why the last command was refused, if it was")
    trajectory_id: str | None = Field(description="The trajectory running, if one is")
    trajectory_progress: float | None = Field(
        description="Fraction of the running (or just finished) trajectory done, 0–1"
    )
    trajectory_paused: bool = Field(description="The running trajectory is paused")


TELEMETRY_FIELDS = frozenset(TelemetrySample.model_fields)


class TelemetryRing:
    """The newest ``capacity`` samples, thread-safe."""

    def __init__(self, capacity: int = 5000) -> None:
        self._lock = threading.Lock()
        self._samples: collections.deque[dict[str, Any]] = collections.deque(maxlen=capacity)
        self._next_seq = 0

    def push(self, sample: dict[str, Any]) -> int:
        """Store ``sample`` with the next ``seq``; returns that seq."""
        with self._lock:
            seq = self._next_seq
            sample["seq"] = seq
            self._samples.append(sample)
            self._next_seq += 1
            return seq

    def latest(self) -> dict[str, Any] | None:
        with self._lock:
            return self._samples[-1] if self._samples else None

    def since(self, seq: int) -> tuple[list[dict[str, Any]], int]:
        """Samples with seq > ``seq`` that are still held, and how many newer ones are lost."""
        with self._lock:
            if not self._samples:
                return [], 0
            first = self._samples[0]["seq"]
            start = max(seq + 1, first)
            missed = max(0, first - (seq + 1))
            offset = start - first
            return list(self._samples)[offset:], missed
