"""Recordings: every telemetry sample to an MCAP file that opens in Foxglove, CSV on request.

A recording is a thread on the console side, not on a client: it survives the client that
started it. It takes every sample from the telemetry ring (the ring holds ten seconds, the
recorder drains it every 50 ms), so ``seq`` is contiguous in the file, and writes, with
foxglove-sdk:

- ``/spar/telemetry``: each sample as JSON, on a channel whose JSON Schema is the telemetry
  sample's (``/api/schema/telemetry``);
- ``/spar/scene``: a ``foxglove.SceneUpdate`` at ~30 Hz — base, tie points, cables (red when
  slack), spine and endpoint — so the robot appears in Foxglove's 3D panel;
- metadata ``spar`` (version, robot name, tick rate, settings) and ``spar.params`` (the full
  parameter set), and each trajectory run during the recording as a JSON attachment.

The writer finishes a chunk every second, so a console killed mid-recording leaves a file that
reads back up to its last flushed chunk.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import foxglove
from foxglove import Channel, Context
from foxglove.channels import SceneUpdateChannel
from foxglove.mcap import MCAPWriteOptions
from foxglove.messages import (
    Color,
    LinePrimitive,
    LinePrimitiveLineType,
    Point3,
    Pose,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Vector3,
)

from server.telemetry import TelemetryRing, TelemetrySample
from sim.kinematics import tie_points
from sim.params import RobotParams

__all__ = ["Recorder", "Recording", "mcap_to_csv", "samples_to_csv"]

TELEMETRY_TOPIC = "/spar/telemetry"
SCENE_TOPIC = "/spar/scene"
SCENE_RATE_HZ = 30.0
FLUSH_EVERY_S = 1.0
DRAIN_EVERY_S = 0.05


@dataclass
class Recording:
    """One recording's bookkeeping."""

    id: str
    path: Path
    started_unix_s: float
    stopped_unix_s: float | None = None
    samples: int = 0
    first_seq: int | None = None
    last_seq: int | None = None
    lost: int = 0
    """Samples the ring dropped before the recorder read them (0 unless the host stalls)."""
    attachments: list[str] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "file": self.path.name,
            "started_unix_s": self.started_unix_s,
            "stopped_unix_s": self.stopped_unix_s,
            "recording": self.stopped_unix_s is None,
            "samples": self.samples,
            "first_seq": self.first_seq,
            "last_seq": self.last_seq,
            "lost": self.lost,
        }


class Recorder:
    """Writes one recording from the ring until stopped."""

    def __init__(
        self,
        ring: TelemetryRing,
        params: RobotParams,
        directory: Path,
        *,
        metadata: dict[str, str],
    ) -> None:
        directory.mkdir(parents=True, exist_ok=True)
        rid = uuid.uuid4().hex[:12]
        self.recording = Recording(
            id=rid, path=directory / f"spar-{rid}.mcap", started_unix_s=time.time()
        )
        self._ring = ring
        self._params = params
        self._ties = tie_points(params.geometry.base_radius_m)
        self._context = Context()
        self._writer = foxglove.open_mcap(
            self.recording.path,
            context=self._context,
            writer_options=MCAPWriteOptions(chunk_size=256 * 1024),
        )
        self._telemetry = Channel(
            TELEMETRY_TOPIC, schema=TelemetrySample.model_json_schema(), context=self._context
        )
        self._scene = SceneUpdateChannel(SCENE_TOPIC, context=self._context)
        self._writer.write_metadata("spar", metadata)
        self._writer.write_metadata(
            "spar.params",
            {section: json.dumps(value) for section, value in dataclasses.asdict(params).items()},
        )
        self._lock = threading.Lock()
        self._stop = threading.Event()
        latest = ring.latest()
        self._last_seq = latest["seq"] if latest is not None else -1
        # robot time t_s → wall clock, for the MCAP log times
        self._epoch_s = self.recording.started_unix_s - (latest["t_s"] if latest else 0.0)
        self._last_scene_t: float | None = None
        self._thread = threading.Thread(target=self._drain_forever, daemon=True)
        self._thread.start()

    def attach_json(self, name: str, document: dict[str, Any]) -> None:
        """Store ``document`` (e.g. a trajectory that ran) as a JSON attachment."""
        now = time.time_ns()
        with self._lock:
            if self.recording.stopped_unix_s is not None:
                return
            self._writer.attach(
                log_time=now,
                create_time=now,
                name=name,
                media_type="application/json",
                data=json.dumps(document).encode(),
            )
            self.recording.attachments.append(name)

    def stop(self) -> Recording:
        """Write what is left, finish the file and return the bookkeeping."""
        self._stop.set()
        self._thread.join(timeout=10.0)
        with self._lock:
            if self.recording.stopped_unix_s is None:
                self._drain()
                self._writer.close()
                self.recording.stopped_unix_s = time.time()
        return self.recording

    def _drain_forever(self) -> None:
        last_flush = time.monotonic()
        while not self._stop.wait(DRAIN_EVERY_S):
            with self._lock:
                if self.recording.stopped_unix_s is not None:
                    return
                self._drain()
                if time.monotonic() - last_flush >= FLUSH_EVERY_S:
                    self._writer.flush()
                    last_flush = time.monotonic()

    def _drain(self) -> None:
        samples, lost = self._ring.since(self._last_seq)
        self.recording.lost += lost
        for sample in samples:
            log_time = int((self._epoch_s + sample["t_s"]) * 1e9)
            self._telemetry.log(sample, log_time=log_time)
            if (
                self._last_scene_t is None
                or sample["t_s"] - self._last_scene_t >= 1 / SCENE_RATE_HZ
            ):
                self._scene.log(self._scene_of(sample), log_time=log_time)
                self._last_scene_t = sample["t_s"]
            self.recording.samples += 1
            if self.recording.first_seq is None:
                self.recording.first_seq = sample["seq"]
            self.recording.last_seq = sample["seq"]
            self._last_seq = sample["seq"]

    def _scene_of(self, sample: dict[str, Any]) -> SceneUpdate:
        x, y, z = sample["endpoint_m"]
        end = Point3(x=x, y=y, z=z)
        cables = []
        for tie, slack in zip(self._ties, sample["cable_slack"], strict=True):
            color = (
                Color(r=1.0, g=0.2, b=0.2, a=1.0) if slack else Color(r=0.1, g=0.6, b=1.0, a=1.0)
            )
            cables.append(
                LinePrimitive(
                    type=LinePrimitiveLineType.LineStrip,
                    points=[Point3(x=float(tie[0]), y=float(tie[1]), z=0.0), end],
                    thickness=0.004,
                    color=color,
                )
            )
        spine = LinePrimitive(
            type=LinePrimitiveLineType.LineStrip,
            points=[Point3(x=0.0, y=0.0, z=0.0), end],
            thickness=0.012,
            color=Color(r=0.85, g=0.85, b=0.85, a=1.0),
        )
        spheres = [
            SpherePrimitive(
                pose=Pose(position=Vector3(x=x, y=y, z=z)),
                size=Vector3(x=0.04, y=0.04, z=0.04),
                color=Color(r=1.0, g=0.8, b=0.1, a=1.0),
            )
        ] + [
            SpherePrimitive(
                pose=Pose(position=Vector3(x=float(t[0]), y=float(t[1]), z=0.0)),
                size=Vector3(x=0.03, y=0.03, z=0.03),
                color=Color(r=0.6, g=0.6, b=0.6, a=1.0),
            )
            for t in self._ties
        ]
        return SceneUpdate(
            entities=[
                SceneEntity(frame_id="base", id="robot", lines=[*cables, spine], spheres=spheres)
            ]
        )


def mcap_to_csv(path: Path) -> str:
    """The telemetry channel of a recording as CSV (see :func:`samples_to_csv`)."""
    from mcap.reader import make_reader

    with path.open("rb") as handle:
        rows = [
            json.loads(message.data)
            for _, _, message in make_reader(handle).iter_messages(topics=[TELEMETRY_TOPIC])
        ]
    return samples_to_csv(rows)


def samples_to_csv(rows: list[dict[str, Any]]) -> str:
    """Telemetry samples as CSV: one row per sample, vectors in columns ``name_0``,
    ``name_1``, ...; lists of strings (warnings, faults) joined with ``;``."""
    header: list[str] = []
    flat_rows = []
    for row in rows:
        flat: dict[str, Any] = {}
        for key, value in row.items():
            if isinstance(value, list) and value and not all(isinstance(v, str) for v in value):
                for k, item in enumerate(value):
                    flat[f"{key}_{k}"] = item
            elif isinstance(value, list):
                flat[key] = ";".join(value)
            else:
                flat[key] = value
        for key in flat:
            if key not in header:
                header.append(key)
        flat_rows.append(flat)
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=header, lineterminator="\n")
    writer.writeheader()
    writer.writerows(flat_rows)
    return out.getvalue()
