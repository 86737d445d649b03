"""Modal frequencies and shapes of the closed-loop flexible robot (eq 9.13, Table 9.2, fig 9.4).

The eigenvalues of A3 with a positive imaginary part are the oscillatory modes; at the vertical
the two bending planes are symmetric, so each bending mode appears twice and is reported once.
A mode shape is the position part of the eigenvector, rotated to be real (the modes are lightly
damped, so the phases are within a few degrees of 0 or 180°) and scaled to a largest component
of 1, for the plane whose base angle θ1 swings (θ2's plane is its mirror).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.flexible import (
    COORDINATES,
    cable_position_gain,
    cable_rate_gain,
    closed_loop_state_matrix,
    linear_model,
)
from sim.params import RobotParams

__all__ = ["Mode", "oscillatory_modes", "parallel_modes"]

_SAME_FREQUENCY = 1e-6
"""Relative gap below which two eigenfrequencies are the same (degenerate) mode."""


@dataclass(frozen=True, kw_only=True)
class Mode:
    """One oscillatory mode of the closed loop."""

    frequency_hz: float
    """Damped natural frequency |λ|/2π of the eigenvalue λ."""
    damping_ratio: float
    shape: dict[str, float]
    """Position amplitudes by coordinate name (m for L and R, rad for angles)."""


def parallel_modes(
    params: RobotParams, spine_length_m: float, *, load_kg: float = 0.0, rate_feedback: bool = True
) -> list[Mode]:
    """The closed-loop modes of the parallel robot at the vertical, ascending in frequency."""
    model = linear_model(params, spine_length_m, load_kg)
    a3, _ = closed_loop_state_matrix(
        model,
        position_gain_n_m=cable_position_gain(params),
        rate_gain_n_s_m=cable_rate_gain(params) if rate_feedback else 0.0,
    )
    return oscillatory_modes(a3, COORDINATES)


def oscillatory_modes(a3: np.ndarray, coordinates: tuple[str, ...]) -> list[Mode]:
    """The oscillatory modes of a closed loop with state (q̇, q), ascending in frequency; shapes
    keyed by ``coordinates`` (the names of q), in the plane where θ1 swings."""
    values, vectors = np.linalg.eig(a3)
    n = len(coordinates)
    upper = values.imag > 1e-9 * np.abs(values)
    values, vectors = values[upper], vectors[n:, upper]
    order = np.argsort(np.abs(values))
    values, vectors = values[order], vectors[:, order]
    modes: list[Mode] = []
    k = 0
    while k < len(values):
        lam = values[k]
        twins = [k]
        while k + len(twins) < len(values) and abs(
            abs(values[k + len(twins)]) - abs(lam)
        ) <= _SAME_FREQUENCY * abs(lam):
            twins.append(k + len(twins))
        modes.append(
            Mode(
                frequency_hz=float(abs(lam) / (2.0 * np.pi)),
                damping_ratio=float(-lam.real / abs(lam)),
                shape=_real_shape(_theta1_plane(vectors[:, twins], coordinates), coordinates),
            )
        )
        k += len(twins)
    return modes


def _theta1_plane(vectors: np.ndarray, coordinates: tuple[str, ...]) -> np.ndarray:
    """The combination of a degenerate pair of mode vectors that leaves θ2 and θ2e still."""
    if vectors.shape[1] == 1:
        return vectors[:, 0]
    other_plane = vectors[[coordinates.index("theta2e"), coordinates.index("theta2")], :]
    _, _, vh = np.linalg.svd(other_plane)
    result: np.ndarray = vectors @ vh[-1].conj()
    return result


def _real_shape(vector: np.ndarray, coordinates: tuple[str, ...]) -> dict[str, float]:
    big = int(np.argmax(np.abs(vector)))
    rotated = vector * np.exp(-1j * np.angle(vector[big]))
    real = rotated.real / np.abs(rotated[big])
    return {name: float(v) for name, v in zip(coordinates, real, strict=True)}
