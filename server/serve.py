"""``spar serve``: check the options, then run the console under uvicorn."""

from __future__ import annotations

import asyncio
import contextlib
from pathlib import Path

import uvicorn

from server.app import ConsoleConfig, create_app
from server.auth import is_loopback, new_token
from sim.params import RobotParams

__all__ = ["ServeError", "serve"]


class ServeError(ValueError):
    """Options the console refuses to start with."""


def serve(
    params: RobotParams,
    *,
    host: str,
    port: int,
    token: str | None,
    robot: str,
    tick_hz: float,
    recordings_dir: Path,
) -> int:
    """Run the console until interrupted; print the URL (with the token) once it listens."""
    if robot != "sim" and not robot.startswith(("tcp://", "serial://")):
        raise ServeError(
            f"--robot {robot!r}: accepted 'sim' (the simulated robot), tcp://HOST:PORT or "
            "serial:///dev/X?baud=N (a controller speaking docs/protocol.md)"
        )
    if not is_loopback(host) and not token:
        raise ServeError(
            f"--host {host}: binding a non-loopback address needs an explicit --token or "
            "SPAR_TOKEN (anyone who can reach the port could move the robot)"
        )
    if not (10.0 <= tick_hz <= 2000.0):
        raise ServeError("--tick-hz: accepted 10 to 2000")
    if not (0 <= port <= 65535):
        raise ServeError("--port: accepted 0 to 65535")
    access = token or new_token()
    config = ConsoleConfig(
        params=params,
        token=access,
        host=host,
        port=port,
        tick_hz=tick_hz,
        recordings_dir=recordings_dir,
        robot=robot,
    )
    server = uvicorn.Server(
        uvicorn.Config(create_app(config), host=host, port=port, log_level="warning")
    )
    shown = "127.0.0.1" if host in ("0.0.0.0", "::") else host

    async def announce() -> None:
        while not server.started and not server.should_exit:
            await asyncio.sleep(0.05)
        if server.started:
            bound = server.servers[0].sockets[0].getsockname()[1]
            print(f"Spar console: http://{shown}:{bound}/?token={access}", flush=True)

    async def run() -> None:
        await asyncio.gather(server.serve(), announce())

    with contextlib.suppress(KeyboardInterrupt):
        asyncio.run(run())
    return 0 if server.started else 1
