"""``spar capture`` as a real process against a real console."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
from mcap.reader import make_reader

from tests.integration.console_server import TOKEN, RunningConsole
from tests.integration.test_cli import spar

PERIOD_S = 0.002
"""The console's default tick, 500 Hz."""


@pytest.mark.parametrize("suffix", [".mcap", ".csv"])
def test_capture_writes_the_stream(console: RunningConsole, tmp_path: Path, suffix: str) -> None:
    out = tmp_path / f"cap{suffix}"
    done = spar("capture", f"{console.base_url}/?token={TOKEN}", "-o", str(out), "--seconds", "1")
    assert done.returncode == 0, done.stderr
    if suffix == ".csv":
        with out.open(encoding="utf-8") as handle:
            rows = list(csv.DictReader(handle))
        seqs = [int(r["seq"]) for r in rows]
        times = [float(r["t_s"]) for r in rows]
        assert "endpoint_m_0" in rows[0]
    else:
        with out.open("rb") as handle:
            reader = make_reader(handle)
            samples = [
                json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/spar/telemetry"])
            ]
            seqs = [sample["seq"] for sample in samples]
            times = [sample["t_s"] for sample in samples]
            missed = {m.name: m.metadata for m in reader.iter_metadata()}["spar.capture"]["missed"]
        assert seqs[-1] - seqs[0] + 1 == len(seqs) + int(missed)  # gaps are the missed count
    # the samples are the loop's own ticks, in order, each one control period of robot time
    # apart (how many ticks a wall-clock second holds depends on the machine: that is `spar
    # bench`'s to measure, not this test's)
    assert seqs == sorted(seqs)
    assert len(seqs) > 50
    span_s = times[-1] - times[0]
    assert span_s == pytest.approx((seqs[-1] - seqs[0]) * PERIOD_S, abs=0.5 * PERIOD_S)


@pytest.mark.parametrize(
    ("url", "out", "message"),
    [
        ("http://127.0.0.1:1/", "x.mcap", "has no ?token="),
        ("ftp://host/?token=a", "x.mcap", "give the console's URL"),
        ("http://127.0.0.1:1/?token=a", "x.txt", "must end in .mcap or .csv"),
        ("http://127.0.0.1:1/?token=a", "x.csv", "cannot reach the console"),
    ],
)
def test_capture_errors(tmp_path: Path, url: str, out: str, message: str) -> None:
    done = spar("capture", url, "-o", str(tmp_path / out), "--seconds", "1")
    assert done.returncode == 2
    assert message in done.stderr
    assert done.stderr.count("\n") == 1
