"""Recordings on a real console: MCAP read back with ``mcap``, contiguous seq, CSV the same."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from mcap.exceptions import EndOfFile, RecordLengthLimitExceeded
from mcap.reader import make_reader
from mcap.records import Channel, Message
from mcap.stream_reader import StreamReader

from tests.integration.console_server import RunningConsole, running_console


@pytest.fixture(scope="module")
def console(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RunningConsole]:
    with running_console(recordings_dir=tmp_path_factory.mktemp("recordings")) as running:
        yield running


@pytest.fixture
def api(console: RunningConsole) -> Iterator[httpx.Client]:
    with console.client() as client:
        yield client


def _record(api: httpx.Client, seconds: float) -> tuple[str, dict[str, Any]]:
    rid = api.post("/api/recordings").json()["id"]
    api.put("/api/setpoint", json={"position_m": [0.1, 0.05, 1.55]})
    spec = {
        "kind": "circle",
        "center_m": [0.0, 0.0, 1.5],
        "radius_m": 0.05,
        "frequency_hz": 1.0,
        "revolutions": 1,
        "plane": "xy",
    }
    api.post(f"/api/trajectories/{api.post('/api/trajectories', json=spec).json()['id']}/run")
    time.sleep(seconds)
    stopped = api.post(f"/api/recordings/{rid}/stop")
    assert stopped.status_code == 200
    return rid, stopped.json()


def test_recording_to_mcap_has_every_sample(api: httpx.Client, tmp_path: Path) -> None:
    rid, info = _record(api, 1.5)
    assert info["recording"] is False
    assert info["lost"] == 0
    data = api.get(f"/api/recordings/{rid}/download", params={"format": "mcap"})
    assert data.status_code == 200
    path = tmp_path / "r.mcap"
    path.write_bytes(data.content)
    with path.open("rb") as handle:
        reader = make_reader(handle)
        summary = reader.get_summary()
        assert summary is not None
        topics = {c.topic: c for c in summary.channels.values()}
        assert set(topics) >= {"/spar/telemetry", "/spar/scene"}
        schema = summary.schemas[topics["/spar/telemetry"].schema_id]
        assert schema.encoding == "jsonschema"
        assert json.loads(schema.data)["title"] == "spar.TelemetrySample"
        assert summary.schemas[topics["/spar/scene"].schema_id].name == "foxglove.SceneUpdate"
        seqs = [
            json.loads(m.data)["seq"]
            for _, _, m in reader.iter_messages(topics=["/spar/telemetry"])
        ]
        scenes = sum(1 for _ in reader.iter_messages(topics=["/spar/scene"]))
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = [a.name for a in reader.iter_attachments()]
    assert len(seqs) == info["samples"] > 600  # 1.5 s at 500 Hz
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))  # contiguous: no sample lost
    assert scenes == pytest.approx(len(seqs) / 500 * 30, rel=0.1)  # ~30 Hz scene
    assert metadata["spar"]["tick_hz"] == "500.0"
    assert "geometry" in metadata["spar.params"]
    assert any(name.startswith("trajectory-") for name in attachments)


def test_csv_export_is_the_same_data(api: httpx.Client) -> None:
    rid, info = _record(api, 0.5)
    mcap_bytes = api.get(f"/api/recordings/{rid}/download").content
    reader = make_reader(io.BytesIO(mcap_bytes))
    from_mcap = [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/spar/telemetry"])]
    text = api.get(f"/api/recordings/{rid}/download", params={"format": "csv"}).text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == len(from_mcap) == info["samples"]
    for row, sample in zip(rows, from_mcap, strict=True):
        assert int(row["seq"]) == sample["seq"]
        assert float(row["endpoint_m_2"]) == sample["endpoint_m"][2]
        assert float(row["cable_tension_n_0"]) == sample["cable_tension_n"][0]


def test_recording_survives_its_client_and_lists(console: RunningConsole) -> None:
    with console.client() as starter:
        rid = starter.post("/api/recordings").json()["id"]
    time.sleep(0.3)  # the starting client is gone; the console keeps recording
    with console.client() as other:
        listed = {r["id"]: r for r in other.get("/api/recordings").json()}
        assert listed[rid]["recording"] is True
        assert other.get(f"/api/recordings/{rid}/download").status_code == 409  # still running
        done = other.post(f"/api/recordings/{rid}/stop").json()
        assert done["samples"] > 100
        assert other.post(f"/api/recordings/{rid}/stop").status_code == 409
        assert other.get("/api/recordings/nope/download").status_code == 404


def test_a_console_killed_mid_recording_leaves_a_readable_file(tmp_path: Path) -> None:
    """SIGKILL the console process while it records: the MCAP reads back up to its last
    flushed chunk (the recorder flushes every second)."""
    script = (
        "import sys, time, httpx\n"
        "from tests.integration.console_server import running_console\n"
        "from pathlib import Path\n"
        f"with running_console(recordings_dir=Path({str(tmp_path)!r})) as c:\n"
        "    with c.client() as api:\n"
        "        api.post('/api/recordings')\n"
        "        print('recording', flush=True)\n"
        "        time.sleep(60)\n"
    )
    with subprocess.Popen(
        [sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, cwd=Path.cwd()
    ) as child:
        try:
            assert child.stdout is not None
            lines = iter(child.stdout.readline, "")
            assert any(line.strip() == "recording" for line in lines)  # after Viser's banner
            time.sleep(2.6)
        finally:
            child.kill()
            child.wait(timeout=10)
    (path,) = tmp_path.glob("spar-*.mcap")
    telemetry: set[int] = set()
    seqs = []
    with path.open("rb") as handle:
        records = StreamReader(handle, skip_magic=False).records
        with contextlib.suppress(RecordLengthLimitExceeded, EndOfFile):
            # the chunk being written when the process died has no length yet: reading
            # stops there, after every flushed chunk
            for record in records:
                if isinstance(record, Channel) and record.topic == "/spar/telemetry":
                    telemetry.add(record.id)
                elif isinstance(record, Message) and record.channel_id in telemetry:
                    seqs.append(json.loads(record.data)["seq"])
    assert len(seqs) >= 500  # at least the first second's chunk: 500 samples
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs)))
