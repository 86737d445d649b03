"""``spar capture``: record the telemetry WebSocket of any running console to MCAP or CSV.

What a user's own script would do with any WebSocket client: connect to
``/ws/telemetry?token=…``, take the samples for a while, write them. The MCAP file has the same
telemetry channel and schema as the console's own recordings; the samples a slow link skipped
are counted in its metadata (and visible as gaps in ``seq``).
"""

from __future__ import annotations

import json
import time
import urllib.parse
import urllib.request
from pathlib import Path
from typing import Any

import foxglove
from foxglove import Channel, Context
from websockets.sync.client import connect

from server.recording import TELEMETRY_TOPIC, samples_to_csv

__all__ = ["CaptureError", "capture"]


class CaptureError(ValueError):
    """A capture that cannot run (bad URL, output name, or the console refusing)."""


def _urls(url: str) -> tuple[str, str, str]:
    """(ws telemetry URL, http schema URL, http health URL) from a console URL with a token."""
    parts = urllib.parse.urlsplit(url)
    if parts.scheme not in ("http", "https", "ws", "wss") or not parts.netloc:
        raise CaptureError(f"{url!r}: give the console's URL, e.g. http://127.0.0.1:8000/?token=…")
    query = urllib.parse.parse_qs(parts.query)
    if "token" not in query:
        raise CaptureError(f"{url!r} has no ?token= (spar serve prints the URL with it)")
    secure = parts.scheme in ("https", "wss")
    ws_query = urllib.parse.urlencode({"token": query["token"][0]})
    ws = urllib.parse.urlunsplit(
        ("wss" if secure else "ws", parts.netloc, "/ws/telemetry", ws_query, "")
    )
    scheme = "https" if secure else "http"
    http = urllib.parse.urlunsplit((scheme, parts.netloc, "/api/schema/telemetry", ws_query, ""))
    health = urllib.parse.urlunsplit((scheme, parts.netloc, "/api/health", "", ""))
    return ws, http, health


def capture(
    url: str, output: Path, *, seconds: float, rate_hz: float | None = None
) -> dict[str, Any]:
    """Capture ``seconds`` of telemetry from the console at ``url`` into ``output``, at
    ``rate_hz`` (default: the console's tick rate, every sample)."""
    if output.suffix not in (".mcap", ".csv"):
        raise CaptureError(f"-o {output}: the file must end in .mcap or .csv")
    ws_url, schema_url, health_url = _urls(url)
    try:
        with urllib.request.urlopen(schema_url, timeout=10) as reply:
            schema = json.load(reply)
        with urllib.request.urlopen(health_url, timeout=10) as reply:
            tick_hz = float(json.load(reply)["tick_hz"])
    except OSError as exc:
        raise CaptureError(f"cannot reach the console at {schema_url}: {exc}") from None
    ws_url += f"&rate_hz={rate_hz if rate_hz is not None else tick_hz:g}"
    samples: list[dict[str, Any]] = []
    missed = 0
    try:
        with connect(ws_url, open_timeout=10, max_size=None) as ws:
            deadline = time.monotonic() + seconds
            while time.monotonic() < deadline:
                sample = json.loads(ws.recv(timeout=max(deadline - time.monotonic(), 0.01)))
                missed += sample.pop("missed", 0) if samples else 0
                sample.pop("missed", None)
                samples.append(sample)
    except TimeoutError:
        pass
    except OSError as exc:
        raise CaptureError(f"cannot stream from {ws_url}: {exc}") from None
    if output.suffix == ".csv":
        output.write_text(samples_to_csv(samples), encoding="utf-8")
    else:
        context = Context()
        with foxglove.open_mcap(output, allow_overwrite=True, context=context) as writer:
            channel = Channel(TELEMETRY_TOPIC, schema=schema, context=context)
            writer.write_metadata(
                "spar.capture", {"url": ws_url.split("?")[0], "missed": str(missed)}
            )
            start = time.time() - (samples[-1]["t_s"] - samples[0]["t_s"] if samples else 0.0)
            for sample in samples:
                t = start + sample["t_s"] - samples[0]["t_s"]
                channel.log(sample, log_time=int(t * 1e9))
    return {"samples": len(samples), "missed": missed, "file": str(output)}
