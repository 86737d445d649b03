"""schemathesis against the console's own OpenAPI document: no request it can generate from
the schema gets a 5xx from a real console on loopback."""

from __future__ import annotations

from typing import Any

import schemathesis
from hypothesis import HealthCheck, settings

from server.app import ConsoleConfig, create_app
from sim.presets import thesis
from tests.integration.console_server import TOKEN, RunningConsole

SCHEMA = schemathesis.openapi.from_dict(
    create_app(ConsoleConfig(params=thesis(), token=TOKEN)).openapi()
)


@SCHEMA.parametrize()
@settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
def test_no_server_errors(case: schemathesis.Case[Any], console: RunningConsole) -> None:
    response = case.call(base_url=console.base_url, headers={"Authorization": f"Bearer {TOKEN}"})
    assert response.status_code < 500, f"{case.method} {case.path}: {response.text[:300]}"
