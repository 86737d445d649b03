"""The console's FastAPI app: factory, lifespan, access checks, REST routes and WebSockets.

The lifespan builds the robot (the simulated robot), the safety gate, the telemetry ring and the
robot loop, and starts the loop thread; requests only talk to the loop through its command
methods and read the ring, so none of them can stall it. Routes follow ``../shared/DESIGN.md``.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import json
import logging
import time
import uuid
from collections.abc import AsyncIterator, Awaitable, Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import viser
import websockets
from fastapi import FastAPI, Header, HTTPException, Request, Response, WebSocket
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, PlainTextResponse
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError
from starlette.websockets import WebSocketDisconnect

from hardware_bridge.backend import BridgeBackend, RobotBackend
from server.analysis_view import AnalysisCache, AnalysisResponse, AnalysisUnavailableError, analyze
from server.auth import COOKIE, AccessPolicy
from server.gate import GateError, MotionLimits, SafetyGate
from server.loop import CommandError, RobotLoop
from server.recording import Recorder, Recording, mcap_to_csv
from server.scene import RobotScene
from server.telemetry import TELEMETRY_FIELDS, TelemetryRing, TelemetrySample
from server.trajectory_specs import SpecError, TrajectorySpec, build, parse_csv
from server.trajectory_validation import TrajectoryReport, validate_trajectory
from sim.params import ParameterError, RobotParams
from sim.robot import SimulatedRobot
from sim.trajectories import Trajectory

__all__ = ["ConsoleConfig", "TeleopMessage", "create_app"]

log = logging.getLogger(__name__)

OPEN_PATHS = frozenset({"/api/health"})
ROBOT_CONNECT_TIMEOUT_S = 5.0
"""How long ``spar serve --robot URL`` waits for the first feedback before the loop starts."""
VISER_CLIENT = Path(viser.__file__).parent / "client" / "build" / "index.html"
WEB_DIR = Path(__file__).resolve().parent.parent / "web"
WEB_FILES = {
    "index.html": "text/html",
    "style.css": "text/css",
    "app.js": "text/javascript",
    "plots.js": "text/javascript",
    "workspace.js": "text/javascript",
    "analysis.js": "text/javascript",
}
VENDOR_FILES = {
    "uPlot.esm.js": (WEB_DIR / "node_modules/uplot/dist/uPlot.esm.js", "text/javascript"),
    "uPlot.min.css": (WEB_DIR / "node_modules/uplot/dist/uPlot.min.css", "text/css"),
}


@dataclass(frozen=True, kw_only=True)
class ConsoleConfig:
    """How the console runs (from ``spar serve``'s options)."""

    params: RobotParams
    token: str
    host: str = "127.0.0.1"
    port: int = 8000
    tick_hz: float = 500.0
    robot: str = "sim"
    recordings_dir: Path = Path("recordings")


# ------------------------------------------------------------------------------ REST models
Coordinate = Annotated[float, Field(ge=-100.0, le=100.0, allow_inf_nan=False)]
"""A base-frame coordinate, m; the robot reaches about 2 m, so ±100 m only keeps it finite."""
Position = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]


class SetpointRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    position_m: Position = Field(description="Endpoint target, m, base frame")
    spine_force_n: float | None = Field(default=None, description="Active spine force, N")


class ConfigPatch(BaseModel):
    """Fields of ``GET /api/config`` that may change; all applied together or none."""

    model_config = ConfigDict(extra="forbid")
    spine_mode: Literal["passive", "active"] | None = None
    spine_reference: Literal["constant", "minimum"] | None = None
    spine_force_n: float | None = Field(default=None, ge=0.0)
    load_kg: float | None = Field(default=None, ge=0.0, le=10.0)
    gravity: bool | None = None
    rate_feedback: bool | None = None
    prefilter_rad_s: float | None = Field(default=None, gt=0.0, le=1000.0)
    max_speed_m_s: float | None = Field(default=None, gt=0.0, le=2.0)
    max_accel_m_s2: float | None = Field(default=None, gt=0.0, le=20.0)
    deadman_s: float | None = Field(default=None, gt=0.0, le=0.5)
    telemetry_rate_hz: float | None = Field(default=None, gt=0.0, le=2000.0)


class LeaseRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    client: str = Field(min_length=1, max_length=64)


# ------------------------------------------------------------------------------ teleop protocol
class SetpointMessage(BaseModel):
    model_config = ConfigDict(extra="forbid")
    type: Literal["setpoint"]
    position_m: Position
    spine_force_n: float | None = None


class EStopMessage(BaseModel):
    model_config = ConfigDict(extra="forbid")
    type: Literal["estop"]


class LeaseMessage(BaseModel):
    model_config = ConfigDict(extra="forbid")
    type: Literal["lease"]
    action: Literal["acquire", "release"]


class HeartbeatMessage(BaseModel):
    model_config = ConfigDict(extra="forbid")
    type: Literal["heartbeat"]


TeleopMessage = Annotated[
    SetpointMessage | EStopMessage | LeaseMessage | HeartbeatMessage, Field(discriminator="type")
]
TELEOP_ADAPTER: TypeAdapter[Any] = TypeAdapter(TeleopMessage)
SPEC_ADAPTER: TypeAdapter[Any] = TypeAdapter(TrajectorySpec)
MAX_UPLOAD_BYTES = 4_000_000
MAX_TRAJECTORIES = 100


class AckReply(BaseModel):
    type: Literal["ack"] = "ack"
    to: str
    seq: int | None = Field(description="The newest telemetry seq when the message was taken")


class ErrorReply(BaseModel):
    type: Literal["error"] = "error"
    reason: str
    detail: str
    nearest_m: list[float] | None = None


class LeaseReply(BaseModel):
    type: Literal["lease"] = "lease"
    holder: str | None
    yours: bool


TELEOP_REPLY_ADAPTER: TypeAdapter[Any] = TypeAdapter(
    Annotated[AckReply | ErrorReply | LeaseReply, Field(discriminator="type")]
)


# ------------------------------------------------------------------------------ the app
@dataclass
class _StoredTrajectory:
    id: str
    name: str
    kind: str
    trajectory: Trajectory
    spine_force_n: np.ndarray | None
    report: TrajectoryReport


@dataclass
class _Console:
    config: ConsoleConfig
    loop: RobotLoop
    gate: SafetyGate
    ring: TelemetryRing
    policy: AccessPolicy
    trajectories: dict[str, _StoredTrajectory] = field(default_factory=dict)
    scene: RobotScene | None = None
    recorders: dict[str, Recorder] = field(default_factory=dict)
    recordings: dict[str, Recording] = field(default_factory=dict)
    analysis: AnalysisCache = field(default_factory=AnalysisCache)

    def validate(self, stored: _StoredTrajectory) -> TrajectoryReport:
        return validate_trajectory(
            self.config.params,
            stored.trajectory,
            self.loop.robot.settings,
            self.gate.limits,
            spine_force_n=stored.spine_force_n,
        )


def _console(request: Request | WebSocket) -> _Console:
    console: _Console = request.app.state.console
    return console


def _refused(error: CommandError) -> HTTPException:
    detail: dict[str, Any] = {"reason": error.reason, "message": error.detail}
    if error.nearest_m is not None:
        detail["nearest_m"] = error.nearest_m
    return HTTPException(status_code=error.status, detail=detail)


def create_app(config: ConsoleConfig) -> FastAPI:
    """The console app for ``config`` (its robot loop starts with the app's lifespan)."""

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        robot: RobotBackend
        if config.robot == "sim":
            robot = SimulatedRobot(config.params)
        else:
            robot = BridgeBackend(config.params, config.robot, control_period_s=1 / config.tick_hz)
        robot.start()
        deadline = time.monotonic() + ROBOT_CONNECT_TIMEOUT_S
        while not robot.connected and time.monotonic() < deadline:
            await asyncio.sleep(0.01)
        if not robot.connected:
            log.warning(
                "robot at %s did not answer in %.1f s: the console starts e-stopped "
                "(link_lost) and connects when it does",
                config.robot,
                ROBOT_CONNECT_TIMEOUT_S,
            )
        gate = SafetyGate(config.params, MotionLimits())
        ring = TelemetryRing(capacity=int(10 * config.tick_hz))
        loop = RobotLoop(robot, gate, ring, tick_hz=config.tick_hz)
        policy = AccessPolicy(token=config.token, host=config.host)
        scene = RobotScene(config.params, ring)
        app.state.console = _Console(
            config=config, loop=loop, gate=gate, ring=ring, policy=policy, scene=scene
        )
        loop.start()
        try:
            yield
        finally:
            for recorder in list(app.state.console.recorders.values()):
                recorder.stop()
            loop.stop()
            scene.stop()
            robot.stop()

    app = FastAPI(
        title="Spar console",
        version="0.1.0",
        description="Teleoperation console for the parallel cable-controlled manipulator. "
        "SI units throughout.",
        lifespan=lifespan,
    )

    @app.middleware("http")
    async def access(
        request: Request, call_next: Callable[[Request], Awaitable[Response]]
    ) -> Response:
        policy = _console(request).policy
        if not policy.host_allowed(request.headers.get("host")):
            return JSONResponse({"detail": "this Host is not served here"}, status_code=400)
        if not policy.origin_allowed(request.headers.get("origin")):
            return JSONResponse({"detail": "cross-origin requests are refused"}, status_code=403)
        if request.url.path not in OPEN_PATHS and not policy.token_ok(
            request.headers, request.query_params, request.cookies
        ):
            return JSONResponse(
                {"detail": "missing or wrong access token (Authorization: Bearer, ?token=)"},
                status_code=401,
            )
        response = await call_next(request)
        if "token" in request.query_params and COOKIE not in request.cookies:
            # a page opened from the printed URL keeps the token for its own later requests
            response.set_cookie(
                COOKIE, request.query_params["token"], httponly=True, samesite="strict"
            )
        return response

    @app.get("/api/health")
    def health(request: Request) -> dict[str, Any]:
        console = _console(request)
        latest = console.ring.latest()
        status = "ok"
        if latest is not None and latest["mode"] == "fault":
            status = "fault"
        elif console.gate.estop.engaged:
            status = "estopped"
        return {
            "status": status,
            "robot": console.config.robot,
            "connected": console.loop.running and console.loop.robot.connected,
            "tick_hz": console.config.tick_hz,
            "uptime_s": time.monotonic() - console.loop.started_s,
        }

    @app.get("/api/state", response_model=TelemetrySample)
    def state(request: Request) -> dict[str, Any]:
        latest = _console(request).ring.latest()
        if latest is None:
            raise HTTPException(status_code=503, detail="the robot loop has not ticked yet")
        return latest

    @app.get(
        "/api/analysis",
        response_model=AnalysisResponse,
        responses={503: {"description": "No usable endpoint yet (no telemetry, link down)"}},
    )
    async def analysis(request: Request) -> AnalysisResponse:
        """The thesis analyses for the configuration now: modes and step comparison of the
        parallel and equivalent serial robots (at the vertical, present spine length), power and
        compliance ellipses at the present endpoint, statics margins over the workspace."""
        console = _console(request)
        latest = console.ring.latest()
        if latest is None:
            raise HTTPException(status_code=503, detail="no telemetry yet: the loop has not ticked")
        if not console.loop.robot.connected:
            raise HTTPException(
                status_code=503, detail="the robot is not connected: there is no current endpoint"
            )
        settings = console.loop.robot.settings
        try:
            return await asyncio.to_thread(
                analyze, console.config.params, settings, latest.get("endpoint_m"), console.analysis
            )
        except AnalysisUnavailableError as exc:
            raise HTTPException(status_code=503, detail=str(exc)) from None

    @app.get("/api/schema/telemetry")
    def telemetry_schema() -> dict[str, Any]:
        return TelemetrySample.model_json_schema()

    @app.get("/api/schema/teleop")
    def teleop_schema() -> dict[str, Any]:
        return {
            "client_to_server": TELEOP_ADAPTER.json_schema(),
            "server_to_client": TELEOP_REPLY_ADAPTER.json_schema(),
        }

    @app.get("/api/config")
    def get_config(request: Request) -> dict[str, Any]:
        console = _console(request)
        settings = dataclasses.asdict(console.loop.robot.settings)
        settings["prefilter_rad_s"] = (
            settings["prefilter_rad_s"] or console.config.params.control.prefilter_rad_s
        )
        return {
            **settings,
            **dataclasses.asdict(console.gate.limits),
            "tick_hz": console.config.tick_hz,
            "spine_force_max_n": console.config.params.spine.active_force_max_n,
            "geometry": dataclasses.asdict(console.config.params.geometry),
            "current_limit_a": console.config.params.amplifier.continuous_current_a,
            "motor_continuous_current_a": console.config.params.motor.continuous_current_a,
            "winding_temp_max_c": console.config.params.motor.winding_temp_max_c,
            "winding_temp_fault_c": (
                console.config.params.motor.winding_temp_max_c
                - console.config.params.motor.winding_temp_fault_margin_c
            ),
        }

    @app.patch("/api/config")
    def patch_config(patch: ConfigPatch, request: Request) -> dict[str, Any]:
        console = _console(request)
        changes = patch.model_dump(exclude_none=True)
        limit_fields = {f.name for f in dataclasses.fields(MotionLimits)}
        robot_changes = {k: v for k, v in changes.items() if k not in limit_fields}
        limit_changes = {k: v for k, v in changes.items() if k in limit_fields}
        rate = limit_changes.get("telemetry_rate_hz")
        tick_hz = console.config.tick_hz
        if rate is not None and rate > tick_hz:
            message = f"telemetry_rate_hz = {rate:g}: at most the tick rate, {tick_hz:g}"
            raise HTTPException(status_code=422, detail=message)
        try:
            new_limits = dataclasses.replace(console.gate.limits, **limit_changes)
            console.loop.configure(**robot_changes)  # validated whole before anything changes
        except ParameterError as exc:
            raise HTTPException(status_code=422, detail=str(exc)) from None
        console.gate.limits = new_limits
        return get_config(request)

    @app.put("/api/setpoint")
    def put_setpoint(
        body: SetpointRequest,
        request: Request,
        x_spar_client: Annotated[str | None, Header()] = None,
    ) -> dict[str, Any]:
        try:
            accepted = _console(request).loop.command(
                body.position_m,
                source="rest",
                client=x_spar_client,
                spine_force_n=body.spine_force_n,
            )
        except CommandError as error:
            raise _refused(error) from None
        return {"accepted": accepted}

    @app.post("/api/motion/stop", status_code=202)
    def motion_stop(request: Request) -> dict[str, Any]:
        _console(request).loop.controlled_stop()
        return {"stopping": True}

    @app.post("/api/motion/pause", status_code=202)
    def motion_pause(request: Request) -> dict[str, Any]:
        """Pause the running trajectory: it brakes to rest on its path."""
        try:
            _console(request).loop.pause_trajectory()
        except CommandError as error:
            raise _refused(error) from None
        return {"paused": True}

    @app.post("/api/motion/resume", status_code=202)
    def motion_resume(request: Request) -> dict[str, Any]:
        """Resume a paused trajectory from where it stopped."""
        try:
            _console(request).loop.resume_trajectory()
        except CommandError as error:
            raise _refused(error) from None
        return {"paused": False}

    @app.post("/api/estop")
    def estop(request: Request) -> dict[str, Any]:
        _console(request).loop.engage_estop("operator (REST)")
        return {"estop": True}

    @app.post("/api/estop/reset")
    def estop_reset(request: Request) -> dict[str, Any]:
        try:
            _console(request).loop.reset_estop()
        except CommandError as error:
            raise _refused(error) from None
        return {"estop": False}

    @app.post("/api/lease")
    def lease_acquire(body: LeaseRequest, request: Request) -> dict[str, Any]:
        gate = _console(request).gate
        try:
            gate.lease.acquire(body.client)
        except GateError as exc:
            raise HTTPException(status_code=409, detail=str(exc)) from None
        return {"holder": gate.lease.holder}

    @app.delete("/api/lease")
    def lease_release(body: LeaseRequest, request: Request) -> dict[str, Any]:
        gate = _console(request).gate
        try:
            gate.lease.release(body.client)
        except GateError as exc:
            raise HTTPException(status_code=409, detail=str(exc)) from None
        return {"holder": gate.lease.holder}

    def summary(stored: _StoredTrajectory) -> dict[str, Any]:
        return {
            "id": stored.id,
            "name": stored.name,
            "kind": stored.kind,
            "duration_s": stored.trajectory.duration_s,
            "report": stored.report.as_json(),
        }

    @app.post(
        "/api/trajectories",
        status_code=201,
        openapi_extra={
            "requestBody": {
                "content": {
                    "application/json": {"schema": SPEC_ADAPTER.json_schema()},
                    "text/csv": {"schema": {"type": "string"}},
                },
                "required": True,
            }
        },
    )
    async def upload_trajectory(request: Request, name: str = "csv") -> dict[str, Any]:
        """Upload a trajectory (JSON spec or ``t_s,x_m,y_m,z_m[,spine_force_n]`` CSV); it is
        validated against the robot as configured now, and the report returned."""
        console = _console(request)
        body = await request.body()
        if len(body) > MAX_UPLOAD_BYTES:
            raise HTTPException(status_code=413, detail="the upload is larger than 4 MB")
        if len(console.trajectories) >= MAX_TRAJECTORIES:
            raise HTTPException(status_code=409, detail="100 trajectories stored: delete some")
        content_type = request.headers.get("content-type", "").split(";")[0].strip()
        try:
            if content_type == "text/csv":
                trajectory, forces = parse_csv(body.decode("utf-8"), name=name)
                kind, title = "csv", name
            elif content_type == "application/json":
                spec = SPEC_ADAPTER.validate_json(body)
                trajectory, forces = build(spec)
                kind, title = spec.kind, spec.name
            else:
                raise HTTPException(
                    status_code=415, detail="send application/json (a spec) or text/csv"
                )
        except ValidationError as exc:
            errors = exc.errors(include_url=False, include_input=False, include_context=False)
            raise HTTPException(status_code=422, detail=errors) from None
        except (SpecError, UnicodeDecodeError) as exc:
            raise HTTPException(status_code=422, detail=str(exc)) from None
        stored = _StoredTrajectory(
            id=uuid.uuid4().hex[:12],
            name=title,
            kind=kind,
            trajectory=trajectory,
            spine_force_n=forces,
            report=TrajectoryReport(
                feasible=False,
                peak_tension_n=0,
                min_tension_n=0,
                peak_current_a=0,
                peak_speed_m_s=0,
            ),
        )
        stored.report = await asyncio.to_thread(console.validate, stored)
        console.trajectories[stored.id] = stored
        return summary(stored)

    @app.get("/api/trajectories")
    def list_trajectories(request: Request) -> list[dict[str, Any]]:
        return [summary(t) for t in _console(request).trajectories.values()]

    def stored_or_404(request: Request, trajectory_id: str) -> _StoredTrajectory:
        stored = _console(request).trajectories.get(trajectory_id)
        if stored is None:
            raise HTTPException(status_code=404, detail=f"no trajectory {trajectory_id!r}")
        return stored

    @app.get("/api/trajectories/{trajectory_id}")
    def get_trajectory(trajectory_id: str, request: Request) -> dict[str, Any]:
        stored = stored_or_404(request, trajectory_id)
        step = max(1, len(stored.trajectory.times_s) // 500)
        return {
            **summary(stored),
            "t_s": stored.trajectory.times_s[::step].tolist(),
            "position_m": stored.trajectory.positions_m[::step].tolist(),
        }

    @app.delete("/api/trajectories/{trajectory_id}", status_code=204)
    def delete_trajectory(trajectory_id: str, request: Request) -> Response:
        stored_or_404(request, trajectory_id)
        del _console(request).trajectories[trajectory_id]
        return Response(status_code=204)

    @app.post("/api/trajectories/{trajectory_id}/run", status_code=202)
    async def run_trajectory(trajectory_id: str, request: Request) -> dict[str, Any]:
        """Run a stored trajectory: re-validated first against the configuration now."""
        console = _console(request)
        stored = stored_or_404(request, trajectory_id)
        stored.report = await asyncio.to_thread(console.validate, stored)
        if not stored.report.feasible:
            raise HTTPException(
                status_code=409,
                detail={
                    "reason": "infeasible",
                    "message": "the trajectory fails validation",
                    "violations": stored.report.violations,
                },
            )
        try:
            console.loop.run_trajectory(stored.id, stored.trajectory, stored.spine_force_n)
        except CommandError as error:
            raise _refused(error) from None
        for recorder in console.recorders.values():
            recorder.attach_json(
                f"trajectory-{stored.id}.json",
                {
                    **summary(stored),
                    "t_s": stored.trajectory.times_s.tolist(),
                    "position_m": stored.trajectory.positions_m.tolist(),
                },
            )
        return {"running": stored.id, "duration_s": stored.trajectory.duration_s}

    @app.post("/api/recordings", status_code=201)
    def start_recording(request: Request) -> dict[str, Any]:
        """Start recording every sample to MCAP; it runs until stopped, whoever started it."""
        console = _console(request)
        if len(console.recorders) >= 4:
            raise HTTPException(status_code=409, detail="4 recordings are running already")
        settings = dataclasses.asdict(console.loop.robot.settings)
        recorder = Recorder(
            console.ring,
            console.config.params,
            console.config.recordings_dir,
            metadata={
                "spar_version": app.version,
                "robot": console.config.robot,
                "params": console.config.params.name,
                "tick_hz": str(console.config.tick_hz),
                "settings": json.dumps(settings),
            },
        )
        rid = recorder.recording.id
        console.recorders[rid] = recorder
        console.recordings[rid] = recorder.recording
        return {"id": rid}

    def recording_or_404(request: Request, recording_id: str) -> Recording:
        recording = _console(request).recordings.get(recording_id)
        if recording is None:
            raise HTTPException(status_code=404, detail=f"no recording {recording_id!r}")
        return recording

    @app.post("/api/recordings/{recording_id}/stop")
    async def stop_recording(recording_id: str, request: Request) -> dict[str, Any]:
        console = _console(request)
        recording = recording_or_404(request, recording_id)
        recorder = console.recorders.pop(recording_id, None)
        if recorder is None:
            raise HTTPException(status_code=409, detail="that recording has stopped already")
        await asyncio.to_thread(recorder.stop)
        return recording.as_json()

    @app.get("/api/recordings")
    def list_recordings(request: Request) -> list[dict[str, Any]]:
        return [r.as_json() for r in _console(request).recordings.values()]

    @app.get("/api/recordings/{recording_id}/download", response_model=None)
    async def download_recording(
        recording_id: str, request: Request, format: Literal["mcap", "csv"] = "mcap"
    ) -> Response:
        recording = recording_or_404(request, recording_id)
        if recording.stopped_unix_s is None:
            raise HTTPException(status_code=409, detail="stop the recording before downloading it")
        if format == "mcap":
            return FileResponse(
                recording.path, media_type="application/octet-stream", filename=recording.path.name
            )
        text = await asyncio.to_thread(mcap_to_csv, recording.path)
        return PlainTextResponse(
            text,
            media_type="text/csv",
            headers={"Content-Disposition": f'attachment; filename="{recording.path.stem}.csv"'},
        )

    @app.get("/", include_in_schema=False)
    def dashboard() -> FileResponse:
        """The operator's console page."""
        return FileResponse(WEB_DIR / "index.html", media_type="text/html")

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon() -> Response:
        return Response(status_code=204)

    @app.get("/web/{name}", include_in_schema=False)
    def web_file(name: str) -> FileResponse:
        """The dashboard's own files (HTML, CSS, ES modules)."""
        path = WEB_DIR / name
        if name not in WEB_FILES or not path.is_file():
            raise HTTPException(status_code=404, detail=f"no file {name!r}")
        return FileResponse(path, media_type=WEB_FILES[name])

    @app.get("/vendor/{name}", include_in_schema=False)
    def vendor_file(name: str) -> FileResponse:
        """Front-end packages installed from the npm registry into web/node_modules."""
        if name not in VENDOR_FILES:
            raise HTTPException(status_code=404, detail=f"no file {name!r}")
        path, media_type = VENDOR_FILES[name]
        if not path.is_file():
            raise HTTPException(
                status_code=503, detail="front-end packages missing: run npm ci --prefix web"
            )
        return FileResponse(path, media_type=media_type)

    @app.get("/viser/", include_in_schema=False)
    def viser_client() -> HTMLResponse:
        """Viser's client page (view-only); it connects back to this same path."""
        return HTMLResponse(VISER_CLIENT.read_text(encoding="utf-8"))

    @app.websocket("/viser")
    @app.websocket("/viser/")
    async def viser_socket(websocket: WebSocket) -> None:
        """Relay the Viser client's WebSocket to Viser's loopback port, behind the token."""
        console = _console(websocket)
        if console.scene is None or not await _admit(websocket, console.policy):
            return
        protocols = websocket.scope.get("subprotocols") or []
        await websocket.accept(subprotocol=protocols[0] if protocols else None)
        upstream_url = f"ws://127.0.0.1:{console.scene.port}"
        async with websockets.connect(
            upstream_url,
            subprotocols=protocols or None,
            max_size=None,
        ) as upstream:

            async def to_viser() -> None:
                while True:
                    message = await websocket.receive()
                    if message["type"] == "websocket.disconnect":
                        return
                    data = message.get("bytes")
                    await upstream.send(data if data is not None else message.get("text", ""))

            async def to_client() -> None:
                async for data in upstream:
                    if isinstance(data, bytes):
                        await websocket.send_bytes(data)
                    else:
                        await websocket.send_text(data)

            tasks = [asyncio.create_task(to_viser()), asyncio.create_task(to_client())]
            with contextlib.suppress(WebSocketDisconnect, websockets.ConnectionClosed):
                await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
            for task in tasks:
                task.cancel()

    @app.websocket("/ws/telemetry")
    async def ws_telemetry(websocket: WebSocket) -> None:
        console = _console(websocket)
        if not await _admit(websocket, console.policy):
            return
        await websocket.accept()
        query = websocket.query_params
        try:
            rate = float(query.get("rate_hz", console.gate.limits.telemetry_rate_hz))
        except ValueError:
            rate = -1.0
        if not (0.0 < rate <= console.config.tick_hz):
            await websocket.close(
                code=1008, reason=f"rate_hz must be a number in (0, {console.config.tick_hz:g}]"
            )
            return
        fields = [f for f in query.get("fields", "").split(",") if f]
        unknown = sorted(set(fields) - TELEMETRY_FIELDS)
        if unknown:
            await websocket.close(code=1008, reason=f"unknown fields: {', '.join(unknown)}")
            return
        keep = set(fields) | {"seq", "t_s"} if fields else None
        await _stream(websocket, console.ring, 1.0 / rate, keep)

    @app.websocket("/ws/teleop")
    async def ws_teleop(websocket: WebSocket) -> None:
        console = _console(websocket)
        if not await _admit(websocket, console.policy):
            return
        await websocket.accept()
        client = websocket.query_params.get("client") or f"teleop-{uuid.uuid4().hex[:8]}"
        try:
            while True:
                text = await websocket.receive_text()
                reply = _teleop(console, client, text)
                await websocket.send_text(reply.model_dump_json())
        except WebSocketDisconnect:
            pass
        finally:
            with contextlib.suppress(GateError):
                console.gate.lease.release(client)

    return app


async def _admit(websocket: WebSocket, policy: AccessPolicy) -> bool:
    """Host, Origin and token checks for a WebSocket; refuses the handshake if they fail."""
    headers = websocket.headers
    if (
        not policy.host_allowed(headers.get("host"))
        or not policy.origin_allowed(headers.get("origin"))
        or not policy.token_ok(headers, websocket.query_params, websocket.cookies)
    ):
        await websocket.close(code=1008, reason="unauthorized")
        return False
    return True


async def _stream(
    websocket: WebSocket, ring: TelemetryRing, period_s: float, keep: set[str] | None
) -> None:
    """Send the newest sample each period, with how many were skipped since the last one."""
    latest = ring.latest()
    last = latest["seq"] - 1 if latest is not None else -1
    try:
        while True:
            newest = ring.latest()
            if newest is not None and newest["seq"] > last:
                message = newest if keep is None else {k: newest[k] for k in keep}
                message = {**message, "missed": newest["seq"] - last - 1}
                last = newest["seq"]
                await websocket.send_text(json.dumps(message))
            await asyncio.sleep(period_s)
    except (WebSocketDisconnect, RuntimeError):
        return


def _teleop(console: _Console, client: str, text: str) -> BaseModel:
    """Handle one teleop message; the reply."""
    try:
        message = TELEOP_ADAPTER.validate_json(text)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        return ErrorReply(reason="malformed", detail=f"{where}: {first['msg']}")
    latest = console.ring.latest()
    seq = latest["seq"] if latest is not None else None
    if isinstance(message, SetpointMessage):
        if console.gate.lease.holder != client:
            return ErrorReply(reason="lease", detail="take the control lease first")
        try:
            console.loop.command(
                message.position_m,
                source="teleop",
                client=client,
                spine_force_n=message.spine_force_n,
            )
        except CommandError as error:
            return ErrorReply(reason=error.reason, detail=error.detail, nearest_m=error.nearest_m)
        return AckReply(to="setpoint", seq=seq)
    if isinstance(message, EStopMessage):
        console.loop.engage_estop(f"operator (teleop {client})")
        return AckReply(to="estop", seq=seq)
    if isinstance(message, LeaseMessage):
        try:
            if message.action == "acquire":
                console.gate.lease.acquire(client)
            else:
                console.gate.lease.release(client)
        except GateError as exc:
            return ErrorReply(reason="lease", detail=str(exc))
        holder = console.gate.lease.holder
        return LeaseReply(holder=holder, yours=holder == client)
    console.loop.keepalive(client)
    return AckReply(to="heartbeat", seq=seq)
