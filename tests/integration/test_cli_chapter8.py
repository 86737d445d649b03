"""``spar analyze power | compliance`` (chapter 8) as real processes: JSON contract, figure,
errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.integration.test_cli import spar, spar_json

SIGNED = {"+radial", "-radial", "+beta", "-beta", "+alpha", "-alpha"}


def _shape(grid: list[list[float]]) -> tuple[int, int]:
    assert all(len(row) == len(grid[0]) for row in grid)
    return len(grid), len(grid[0])


def test_power_contract_and_plot(tmp_path: Path) -> None:
    plot = tmp_path / "power.png"
    doc = spar_json("analyze", "power", "--lengths", "3", "--angles", "4", "--plot", str(plot))
    assert set(doc) == {
        "spine_length_m",
        "spine_angle_rad",
        "base_angle_rad",
        "gravity",
        "spine_constant_ratio",
        "link",
        "cable",
        "spine_force_ratio",
        "principal",
        "spine_power_ratio",
    }
    assert doc["spine_length_m"] == pytest.approx([0.508, 1.27, 2.032])  # 20–80 in
    assert doc["spine_angle_rad"][-1] == pytest.approx(math.radians(60.0))
    assert doc["gravity"] is False
    assert doc["spine_constant_ratio"] == 3.0
    for part in ("link", "cable", "spine_force_ratio"):
        assert set(doc[part]) == SIGNED
        assert all(_shape(grid) == (3, 4) for grid in doc[part].values())
    assert set(doc["principal"]) == {"lc_eigenvalues", "directions", "effectiveness"}
    assert len(doc["principal"]["directions"][2][3]) == 3  # three eigenvectors [x, y, z]
    assert np.array(doc["cable"]["-radial"]) == pytest.approx(np.array(doc["link"]["-radial"]))
    assert doc["cable"]["+radial"][1][2] == pytest.approx(3.0)
    assert doc["spine_power_ratio"][2][0] == pytest.approx(2 / 3 + 1 / 3 * (12 / 80) ** 2)
    assert plot.read_bytes()[:4] == b"\x89PNG"


def test_compliance_contract_and_plot(tmp_path: Path) -> None:
    plot = tmp_path / "compliance.png"
    doc = spar_json(
        "analyze", "compliance", "--spine-length-m", "1.0", "2.0", "--lengths", "2", "--plot",
        str(plot),
    )  # fmt: skip
    assert set(doc) == {
        "spine_length_m",
        "spine_angle_rad",
        "base_angle_rad",
        "directional",
        "principal",
    }
    assert set(doc["directional"]) == {"radial", "beta", "alpha"}
    assert _shape(doc["directional"]["beta"]) == (2, 7)
    assert set(doc["principal"]) == {"lc_eigenvalues", "directions"}
    eig = doc["principal"]["lc_eigenvalues"][1][6]
    assert eig == sorted(eig)
    assert doc["directional"]["radial"][0][0] < doc["directional"]["beta"][0][0]  # stiff radially
    assert plot.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("analyze", "compliance", "--lengths", "1"),
            "spar: error: --lengths and --angles must each be between 2 and 200\n",
        ),
        (
            ("analyze", "power", "--spine-constant-ratio", "0"),
            "spar: error: --spine-constant-ratio 0: Ks/Km must be > 0\n",
        ),
    ],
)
def test_chapter8_errors_are_one_line_and_exit_2(args: tuple[str, ...], message: str) -> None:
    done = spar(*args)
    assert done.returncode == 2
    assert done.stderr == message
    assert done.stdout == ""
