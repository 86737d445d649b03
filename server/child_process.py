"""``spar`` subcommands run as child processes, for the benchmarks and the process-level tests."""

from __future__ import annotations

import contextlib
import subprocess
import sys
import tempfile
from collections.abc import Iterator

__all__ = ["spar_child"]


@contextlib.contextmanager
def spar_child(*args: str) -> Iterator[tuple[subprocess.Popen[str], str]]:
    """``spar ARGS`` in its own process: the process and the address in the first line it
    prints that starts with "Spar" (its stderr is shown if it exits before printing one).
    The child is terminated on exit."""
    with tempfile.TemporaryFile(mode="w+") as errors:
        child = subprocess.Popen(
            [sys.executable, "-m", "server.cli", *args],
            stdout=subprocess.PIPE,
            stderr=errors,
            text=True,
        )
        try:
            assert child.stdout is not None
            line = next(
                (text for text in iter(child.stdout.readline, "") if text.startswith("Spar")), ""
            )
            if not line:
                errors.seek(0)
                raise RuntimeError(f"spar {args[0]} did not start: {errors.read()[-2000:]}")
            yield child, line.split(": ", 1)[1].strip()
        finally:
            child.terminate()
            child.wait(timeout=10)
            if child.stdout is not None:
                child.stdout.close()
