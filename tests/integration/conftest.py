"""Fixtures of the integration tests: a console on loopback shared by a module's tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.integration.console_server import RunningConsole, running_console


@pytest.fixture(scope="module")
def console() -> Iterator[RunningConsole]:
    """A console with the simulated robot, started once per test module (a module that needs
    another, e.g. its own recordings folder, defines its own ``console``)."""
    with running_console() as running:
        yield running
