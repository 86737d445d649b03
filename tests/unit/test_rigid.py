"""The rigid-spine equations (Appendix 9.1): energy conservation and agreement with statics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sim.kinematics import endpoint_from_joint
from sim.params import RobotParams
from sim.rigid import rigid_spine_energy, rigid_spine_terms
from sim.statics import LoadCase, generalized_gravity


@pytest.mark.parametrize("load_kg", [0.0, 0.45])
def test_rigid_equations_conserve_energy(params: RobotParams, load_kg: float) -> None:
    """With Q = 0, H q̈ = −h − G conserves T + U (relative drift under 1e-8 over 2 s, DOP853 at
    rtol 1e-11): the h terms, with Appendix 9.1's typo corrected, are Lagrange's."""

    def rates(_: float, y: np.ndarray) -> np.ndarray:
        terms = rigid_spine_terms(params, y[:3], y[3:], load_kg=load_kg)
        return np.concatenate([y[3:], -(terms.velocity + terms.gravity) / terms.inertia])

    start = np.array([0.3, 1.2, 1.7, 0.4, -0.3, 0.2])
    solution = solve_ivp(rates, (0.0, 2.0), start, method="DOP853", rtol=1e-11, atol=1e-12)
    energies = [rigid_spine_energy(params, y[:3], y[3:], load_kg=load_kg) for y in solution.y.T]
    assert max(abs(e - energies[0]) for e in energies) < 1e-8 * abs(energies[0])
    assert np.ptp(solution.y[0]) > 0.1  # it really moved


def test_rigid_gravity_equals_the_statics_generalized_gravity(params: RobotParams) -> None:
    """G of Appendix 9.1 is the same potential's gradient as ``sim.statics`` uses (which lumps
    nothing at the endpoint): reordered from (R, θ1, θ2) to (θ1, θ2, R)."""
    for joint in ([1.6, 0.3, 1.3], [2.0, -0.7, 1.9], [1.1, 0.0, math.pi / 2]):
        r, t1, t2 = joint
        rigid = rigid_spine_terms(params, [t1, t2, r], [0.0, 0.0, 0.0], load_kg=0.3).gravity
        statics = generalized_gravity(params, joint, LoadCase(load_mass_kg=0.3))
        np.testing.assert_allclose(rigid, [statics[1], statics[2], statics[0]], rtol=1e-12)
        assert np.all(np.isfinite(endpoint_from_joint(joint)))


def test_inertia_is_diagonal_and_decoupled_at_the_vertical(params: RobotParams) -> None:
    """Eq 9.7: at the vertical and at rest the spine is three uncoupled equations with
    H11 = H22 = Mp Lc1² + Mr Lc2² + Iprx and H33 = Mr; the h terms vanish."""
    terms = rigid_spine_terms(params, [0.0, math.pi / 2, 1.7], [0.0, 0.0, 0.0])
    assert terms.inertia[0] == pytest.approx(terms.inertia[1], rel=1e-12)
    assert terms.inertia[2] == pytest.approx(params.masses.rod_mass_kg)
    np.testing.assert_allclose(terms.velocity, 0.0, atol=1e-15)


def test_printed_h21_typo(params: RobotParams) -> None:
    """Appendix 9.1 prints h(2,1) with sinθ1 where Lagrange gives sinθ2: at θ1 = 0 the printed
    term vanishes, but a spinning tilted spine does feel the centrifugal torque."""
    terms = rigid_spine_terms(params, [0.0, 1.2, 1.7], [2.0, 0.0, 0.0])
    assert terms.velocity[1] != pytest.approx(0.0, abs=1e-3)
