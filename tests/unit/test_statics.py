"""Statics invariants (thesis chapter 4): equilibrium, the minimum spine force, the maximum load
and the gravity terms, each checked against an independent computation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim.kinematics import (
    FloatArray,
    endpoint_from_spherical,
    jacobian_endpoint_to_cable,
    jacobian_joint_to_endpoint,
    joint_from_endpoint,
    tie_points,
)
from sim.params import RobotParams
from sim.statics import (
    LoadCase,
    cable_tensions,
    generalized_gravity,
    gravity_endpoint_force,
    gravity_potential,
    max_load,
    min_spine_force,
    solve_statics,
)
from sim.statics_map import spine_force_reach_m
from sim.units import foot, lbf, lbm
from tests.conftest import PARAMS, design_points, numeric_jacobian

cases = st.builds(
    LoadCase,
    load_mass_kg=st.floats(0.0, 2.0),
    external_force_n=st.tuples(*[st.floats(-5.0, 5.0)] * 3),
    spine_gravity=st.booleans(),
    load_gravity=st.booleans(),
    counterbalance=st.booleans(),
)


def _residuals(
    params: RobotParams, x: FloatArray, tensions: FloatArray, spine_force: float, case: LoadCase
) -> tuple[FloatArray, float]:
    """Moment balance of the whole spine about the pivot and axial balance of the rod, from the
    physical bodies (cables pulling toward the tie points, each weight at its own centroid) —
    independent of the virtual-work form used by ``sim.statics``."""
    m = params.masses
    g = np.array([0.0, 0.0, -params.environment.gravity_m_s2])
    r = float(np.linalg.norm(x))
    u = x / r
    to_ties = tie_points(params.geometry.base_radius_m) - x
    cable_force = (
        tensions[:, np.newaxis] * to_ties / np.linalg.norm(to_ties, axis=1)[:, None]
    ).sum(axis=0)
    endpoint_force = cable_force + np.asarray(case.external_force_n)
    if case.load_gravity:
        endpoint_force = endpoint_force + case.load_mass_kg * g
    moment = np.cross(x, endpoint_force)
    rod_weight = m.rod_mass_kg * g if case.spine_gravity else np.zeros(3)
    if case.spine_gravity:
        moment = moment + np.cross(m.rod_cg_m(r) * u, rod_weight)
        moment = moment + np.cross(m.cylinder_cg_m * u, m.cylinder_mass_kg * g)
    if case.counterbalance:
        moment = moment + np.cross(-m.counterweight_offset_m * u, m.counterweight_mass_kg * g)
    axial = float((endpoint_force + rod_weight) @ u) + spine_force
    return moment, axial


@given(design_points(), cases, st.floats(0.0, 300.0))
def test_equilibrium_residual_is_zero(x: FloatArray, case: LoadCase, spine_force: float) -> None:
    """Eq 4.2: the tensions balance spine force, loads and gravity on the physical bodies."""
    tensions = cable_tensions(PARAMS, x, spine_force, case)
    moment, axial = _residuals(PARAMS, x, tensions, spine_force, case)
    scale = 1.0 + spine_force + float(np.abs(tensions).max())
    np.testing.assert_allclose(moment, 0.0, atol=1e-9 * scale)
    assert axial == pytest.approx(0.0, abs=1e-9 * scale)


@given(design_points(), cases, st.floats(0.0, 1.0))
def test_cables_taut_exactly_when_spine_force_reaches_the_minimum(
    x: FloatArray, case: LoadCase, fraction: float
) -> None:
    """Eq 4.5: at F_smin one cable is at zero tension and none below; any less force slackens
    one; any more keeps all three taut."""
    fs_min = float(min_spine_force(PARAMS, x, case))
    assert math.isfinite(fs_min)
    at_min = cable_tensions(PARAMS, x, fs_min, case)
    scale = 1.0 + float(np.abs(at_min).max())
    assert at_min.min() >= -1e-9 * scale
    if fs_min > 0.0:
        assert at_min.min() == pytest.approx(0.0, abs=1e-9 * scale)
        below = cable_tensions(PARAMS, x, fs_min * fraction - 1e-6, case)
        assert below.min() < 0.0
    above = cable_tensions(PARAMS, x, fs_min + 1.0 + 50.0 * fraction, case)
    assert above.min() > 0.0


@given(design_points(), cases, st.floats(0.0, 300.0))
def test_max_load_is_where_the_first_cable_goes_slack(
    x: FloatArray, case: LoadCase, spine_force: float
) -> None:
    """Eq 4.6: scaling the load to F_emax leaves one cable at zero tension, the rest taut, and a
    little more load slackens one."""
    load = float(max_load(PARAMS, x, spine_force, case))
    if not math.isfinite(load) or load == 0.0:
        return
    g = PARAMS.environment.gravity_m_s2
    weight = np.array(case.external_force_n) + np.array(
        [0.0, 0.0, -case.load_mass_kg * g if case.load_gravity else 0.0]
    )
    norm = float(np.linalg.norm(weight))
    direction = weight / norm if norm > 0.0 else np.array([0.0, 0.0, -1.0])
    scaled = LoadCase(
        external_force_n=(load * direction[0], load * direction[1], load * direction[2]),
        spine_gravity=case.spine_gravity,
        load_gravity=False,
        counterbalance=case.counterbalance,
    )
    tensions = cable_tensions(PARAMS, x, spine_force, scaled)
    scale = 1.0 + float(np.abs(tensions).max())
    assert tensions.min() == pytest.approx(0.0, abs=1e-8 * scale)
    more = dataclasses.replace(scaled, external_force_n=tuple((1.01 * load + 1e-3) * direction))
    assert cable_tensions(PARAMS, x, spine_force, more).min() < 0.0


@given(design_points(), cases)
def test_gravity_force_is_minus_the_gradient_of_the_potential(
    x: FloatArray, case: LoadCase
) -> None:
    numeric = numeric_jacobian(lambda v: np.atleast_1d(gravity_potential(PARAMS, v, case)), x)[0]
    np.testing.assert_allclose(gravity_endpoint_force(PARAMS, x, case), -numeric, atol=1e-6)


@given(design_points(), cases)
def test_generalized_gravity_is_the_endpoint_force_mapped_by_virtual_work(
    x: FloatArray, case: LoadCase
) -> None:
    """Appendix 9.1's G (with the load added) equals J_δᵀ ∇U: two derivations agree."""
    q = joint_from_endpoint(x)
    mapped = -(jacobian_joint_to_endpoint(q).T @ gravity_endpoint_force(PARAMS, x, case))
    np.testing.assert_allclose(generalized_gravity(PARAMS, q, case), mapped, atol=1e-9)


def test_tension_sign_maps_to_the_thesis_compression_convention(params: RobotParams) -> None:
    """Eq 4.2 as printed, J_xeᵀ T_L + F_s = F_e, holds with T_L = −cable_tension_n and
    F_e = −(environment force + endpoint-equivalent gravity)."""
    x = endpoint_from_spherical(1.8, math.radians(40.0), 0.3)
    case = LoadCase(load_mass_kg=0.45, external_force_n=(1.0, -2.0, 0.5))
    spine_force = 110.0
    t_l = -cable_tensions(params, x, spine_force, case)
    f_s = spine_force * x / np.linalg.norm(x)
    f_e = -(np.array(case.external_force_n) + gravity_endpoint_force(params, x, case))
    np.testing.assert_allclose(jacobian_endpoint_to_cable(x, 0.3048).T @ t_l + f_s, f_e, atol=1e-9)


def test_vertical_spine_in_zero_gravity_shares_the_spine_force_equally(
    params: RobotParams,
) -> None:
    """By symmetry each cable carries F_s/3 along the spine: t = F_s·L/(3R)."""
    r = 1.5
    result = solve_statics(params, [0.0, 0.0, r], LoadCase.weightless(), spine_force_n=90.0)
    expected = 90.0 * math.hypot(r, params.geometry.base_radius_m) / (3.0 * r)
    np.testing.assert_allclose(result.cable_tension_n, expected, rtol=1e-12)
    assert result.taut
    assert result.min_spine_force_n == 0.0  # nothing to hold against


def test_vertical_unloaded_minimum_spine_force_carries_the_rod(params: RobotParams) -> None:
    """Vertical, no load: only the rod's weight must be pushed up, so F_smin = Mr·g."""
    result = solve_statics(params, [0.0, 0.0, 1.5], LoadCase())
    expected = params.masses.rod_mass_kg * params.environment.gravity_m_s2
    assert result.min_spine_force_n == pytest.approx(expected, rel=1e-9)
    np.testing.assert_allclose(result.cable_tension_n, 0.0, atol=1e-9)


def test_below_the_minimum_the_result_says_slack(params: RobotParams) -> None:
    x = endpoint_from_spherical(2.0, math.radians(55.0), 1.0)
    fs_min = solve_statics(params, x, LoadCase()).min_spine_force_n
    result = solve_statics(params, x, LoadCase(), spine_force_n=0.5 * fs_min)
    assert not result.taut
    assert min(result.cable_tension_n) < 0.0


def test_omitted_spine_force_means_the_minimum(params: RobotParams) -> None:
    x = endpoint_from_spherical(2.0, math.radians(30.0), 2.0)
    result = solve_statics(params, x, LoadCase(load_mass_kg=0.45))
    assert result.spine_force_n == result.min_spine_force_n
    assert result.taut


def test_gravity_switches_each_remove_their_own_term(params: RobotParams) -> None:
    x = endpoint_from_spherical(2.0, math.radians(45.0), 0.0)
    g = params.environment.gravity_m_s2
    only_load = LoadCase(load_mass_kg=1.0, spine_gravity=False, counterbalance=False)
    np.testing.assert_allclose(gravity_endpoint_force(params, x, only_load), [0.0, 0.0, -g])
    nothing = LoadCase(
        load_mass_kg=1.0, spine_gravity=False, load_gravity=False, counterbalance=False
    )
    np.testing.assert_allclose(gravity_endpoint_force(params, x, nothing), 0.0)
    # the counterweight pulls the spine back toward the vertical: its force points inward
    only_cw = LoadCase(spine_gravity=False, load_gravity=False)
    horizontal = gravity_endpoint_force(params, x, only_cw)[:2]
    assert float(horizontal @ x[:2]) < 0.0


def test_batched_statics_matches_pointwise(params: RobotParams) -> None:
    x = endpoint_from_spherical(np.array([1.0, 1.5, 2.0]), np.radians([10.0, 35.0, 60.0]), 0.4)
    case = LoadCase(load_mass_kg=0.3)
    batched = min_spine_force(params, x, case)
    pointwise = [float(min_spine_force(params, p, case)) for p in x]
    np.testing.assert_allclose(batched, pointwise, rtol=1e-12)


def test_max_load_ends_of_its_range(params: RobotParams) -> None:
    tilted = endpoint_from_spherical(2.0, math.radians(50.0), 0.5)
    # no spine force: the tilted spine's own weight already slackens a cable, no load helps
    assert float(max_load(params, tilted, 0.0, LoadCase())) == 0.0
    # a load pulling the vertical endpoint straight up only ever tightens the cables
    upward = LoadCase(external_force_n=(0.0, 0.0, 1.0), spine_gravity=False, counterbalance=False)
    assert float(max_load(params, [0.0, 0.0, 1.5], 50.0, upward)) == math.inf


def test_the_robot_load_case_switches_every_gravity_term_together() -> None:
    """``LoadCase.robot``: the operator's gravity switch is all of spine, load and counterweight
    (the bench) or none of them (the space case, ch 4 item 6)."""
    assert LoadCase.robot(load_mass_kg=0.5) == LoadCase(load_mass_kg=0.5)
    off = LoadCase.robot(load_mass_kg=0.5, gravity=False)
    assert off == LoadCase.weightless(load_mass_kg=0.5)
    assert (off.spine_gravity, off.load_gravity, off.counterbalance) == (False, False, False)


def test_spine_force_reach_is_where_the_minimum_reaches_the_force(params: RobotParams) -> None:
    """``spine_force_reach_m``: at the returned length the worst-case eq 4.5 minimum equals the
    force; a force no pose in the range needs gives None."""
    loaded = LoadCase(load_mass_kg=lbm(1.0))
    reach = spine_force_reach_m(
        params, loaded, lbf(25.0), spine_angle_rad=math.radians(60.0), low_m=foot(4), high_m=foot(8)
    )
    assert reach is not None
    alphas = np.linspace(0.0, 2.0 * math.pi, 120, endpoint=False)
    worst = min_spine_force(
        params, endpoint_from_spherical(reach, math.radians(60.0), alphas), loaded
    )
    assert float(worst.max()) == pytest.approx(lbf(25.0), rel=1e-6)
    assert (
        spine_force_reach_m(
            params, loaded, lbf(500.0), spine_angle_rad=0.5, low_m=foot(4), high_m=foot(8)
        )
        is None
    )
