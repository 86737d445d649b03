"""docker-compose.yml and the Dockerfile, checked by reading them (no Docker engine here):
every command they run parses in the ``spar`` CLI, and the ports, environment, health checks
and copied files they name exist."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from server.app import ConsoleConfig, create_app
from server.cli import build_parser
from sim.presets import thesis

ROOT = Path(__file__).resolve().parents[2]


def _compose() -> dict[str, Any]:
    document: dict[str, Any] = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    return document


def test_two_services_from_one_image() -> None:
    services = _compose()["services"]
    assert set(services) == {"console", "emulator"}
    assert all(service["build"] == "." for service in services.values())


def test_the_commands_parse_in_the_cli() -> None:
    parser = build_parser()
    services = _compose()["services"]
    for service in services.values():
        command = service["command"]
        assert command[0] == "spar"
        parser.parse_args(command[1:])  # raises SystemExit if an option does not exist
    console = parser.parse_args(services["console"]["command"][1:])
    emulator = parser.parse_args(services["emulator"]["command"][1:])
    assert console.command == "serve"
    assert emulator.command == "emulate"
    # the console dials the emulator's service name and listening port
    listen_port = emulator.listen.rsplit(":", 1)[1]
    assert console.robot == f"tcp://emulator:{listen_port}"
    assert f"{listen_port}" in services["emulator"]["expose"]
    assert console.host == "0.0.0.0"


def test_ports_token_and_health_checks() -> None:
    services = _compose()["services"]
    console = build_parser().parse_args(services["console"]["command"][1:])
    published = services["console"]["ports"][0]
    assert published.endswith(f":{console.port}")
    assert published.startswith("127.0.0.1:")  # published on the host's loopback only
    assert "SPAR_TOKEN" in services["console"]["environment"]  # what spar serve reads
    assert "SPAR_TOKEN" in (ROOT / "server" / "cli.py").read_text()
    health = " ".join(services["console"]["healthcheck"]["test"])
    path = re.search(r"http://127\.0\.0\.1:(\d+)(/[\w/]+)", health)
    assert path is not None
    assert int(path.group(1)) == console.port
    app = create_app(ConsoleConfig(params=thesis(), token="t"))
    routes = {getattr(route, "path", None) for route in app.routes}
    assert path.group(2) in routes
    assert "7001" in " ".join(services["emulator"]["healthcheck"]["test"])
    assert services["console"]["depends_on"]["emulator"]["condition"] == "service_healthy"


def test_dockerfile_copies_what_exists_and_exposes_the_ports() -> None:
    text = (ROOT / "Dockerfile").read_text()
    for source in re.findall(r"^COPY (.+) \S+$", text, flags=re.MULTILINE):
        for name in source.split():
            assert (ROOT / name).exists(), name
    exposed = set(re.search(r"^EXPOSE (.+)$", text, flags=re.MULTILINE).group(1).split())  # type: ignore[union-attr]
    assert {"8000", "7001"} <= exposed
    assert "requirements.lock" in text  # the image installs the locked versions
