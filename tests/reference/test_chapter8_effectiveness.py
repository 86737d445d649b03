"""Power effectiveness, chapter 8 (eqs 8.5–8.12, fig 8.1), over the figure's workspace.

Fig 8.1's conditions: spine lengths 20–80 in, spine angles 0–60°, base radius 12 in, base angle
0, zero gravity; here every 10 in and 10° (``sim.effectiveness.FIGURE_8_*``). The thesis states
its results in words, so each test says how a word is read and what the model gives. Exact
identities (closed forms, the statics cross-check) are asserted to rounding (``EXACT``).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings

from sim.effectiveness import (
    LONG_SPINE_POWER_RATIO,
    RADIAL_EIGENVALUE_LIMIT,
    SIGNED_DIRECTIONS,
    SPINE_CONSTANT_RATIO,
    THREE_MOTOR_SPINE_RATIO,
    EffectivenessMap,
    effectiveness_map,
    lc_matrix,
    power_effectiveness,
    spine_frame,
    spine_power_ratio,
)
from sim.fits import log_log_slope
from sim.kinematics import (
    FloatArray,
    cable_lengths,
    endpoint_from_cable_lengths,
    endpoint_from_spherical,
    jacobian_cable_to_endpoint,
)
from sim.params import RobotParams
from sim.statics import LoadCase, cable_tensions, min_spine_force
from sim.units import inch, lbf
from tests.conftest import PARAMS, design_points, numeric_jacobian

pytestmark = pytest.mark.reference

EXACT = 1e-9
"""Relative tolerance for identities that hold to rounding."""
KW_EQ_8_2 = lbf(3.49)
"""Eq 8.2's overall winch constant, 3.49 lbf/√W (it cancels from every effectiveness)."""
TANGENTIAL = ("+beta", "-beta", "+alpha", "-alpha")


@functools.cache
def _map(spine_constant_ratio: float = SPINE_CONSTANT_RATIO) -> EffectivenessMap:
    return effectiveness_map(PARAMS, spine_constant_ratio=spine_constant_ratio)


def test_figure_conditions(params: RobotParams) -> None:
    """Fig 8.1: "base radius of 12 inches", spine lengths 20–80 in, angles to 60°."""
    grid = _map()
    assert params.geometry.base_radius_m == pytest.approx(inch(12.0), rel=EXACT)
    assert grid.spine_length_m[[0, -1]] == pytest.approx([inch(20.0), inch(80.0)], rel=EXACT)
    assert grid.spine_angle_rad[[0, -1]] == pytest.approx([0.0, math.radians(60.0)], abs=EXACT)
    assert grid.base_angle_rad == 0.0


@settings(max_examples=40)
@given(design_points())
def test_lc_is_the_cable_to_endpoint_jacobian_squared(x: FloatArray) -> None:
    """Eq 8.5: LC = JX JXᵀ with JX = ∂x_e/∂L (eq 3.8). Checked against central differences of
    the closed-form endpoint from cable lengths (Appendix 3.2; step 1 µm: rounding ~ε·|x|/h
    ≈ 1e-10 and truncation ~h²/L² ≈ 1e-12 of the largest entry, asserted 1e-8 of it) and
    against the closed-form J_E (to rounding)."""
    rb = PARAMS.geometry.base_radius_m
    lengths = cable_lengths(x, rb)
    numeric = numeric_jacobian(lambda cables: endpoint_from_cable_lengths(cables, rb), lengths)
    lc = lc_matrix(PARAMS, x)
    assert np.max(np.abs(lc - numeric @ numeric.T)) <= 1e-8 * np.max(np.abs(lc))
    closed = jacobian_cable_to_endpoint(lengths, rb)
    assert lc == pytest.approx(closed @ closed.T, rel=EXACT, abs=EXACT)
    assert np.all(np.linalg.eigvalsh(lc) > 0.0)


@pytest.mark.parametrize(
    ("length_in", "angle_deg", "base_deg"),
    [(30.0, 0.0, 0.0), (60.0, 35.0, 0.0), (75.0, 55.0, 70.0)],
)
@pytest.mark.parametrize("key", SIGNED_DIRECTIONS)
def test_effectiveness_is_force_per_root_watt_of_the_statics_tensions(
    params: RobotParams, length_in: float, angle_deg: float, base_deg: float, key: str
) -> None:
    """Eqs 8.2–8.9 against ``sim.statics``: a 10 N force F_e along the direction, the drives'
    losses Σ(T/Kw)² from the equilibrium tensions. Link case: no spine (tensions at zero spine
    force; negative ones are links pushing), |F_e|/(Kw√P) = 1/√(dᵀLCd). Cable case: the spine at
    its eq 4.5 minimum (every cable taut; one just slack unless no spine force is needed, as
    pulling in along −i_R) plus its own losses (F_s/Ks)² with Ks = 3 Kw (eq 8.9). To rounding."""
    x = endpoint_from_spherical(inch(length_in), math.radians(angle_deg), math.radians(base_deg))
    frame = spine_frame(x)
    sign, name = (1.0 if key[0] == "+" else -1.0), key[1:]
    force_n = 10.0
    f_e = sign * force_n * frame[name]
    case = LoadCase(
        external_force_n=(float(-f_e[0]), float(-f_e[1]), float(-f_e[2])),
        spine_gravity=False,
        load_gravity=False,
        counterbalance=False,
    )
    result = power_effectiveness(params, x)

    link_power_w = float(np.sum((cable_tensions(params, x, 0.0, case) / KW_EQ_8_2) ** 2))
    assert force_n / (KW_EQ_8_2 * math.sqrt(link_power_w)) == pytest.approx(
        result.link[key], rel=EXACT
    )

    spine_n = float(min_spine_force(params, x, case))
    tensions = cable_tensions(params, x, spine_n, case)
    assert tensions.min() >= -1e-9 * force_n
    if spine_n > 0.0:
        assert tensions.min() == pytest.approx(0.0, abs=1e-9 * force_n)
    spine_power_w = (spine_n / (SPINE_CONSTANT_RATIO * KW_EQ_8_2)) ** 2
    cable_power_w = float(np.sum((tensions / KW_EQ_8_2) ** 2)) + spine_power_w
    assert force_n / (KW_EQ_8_2 * math.sqrt(cable_power_w)) == pytest.approx(
        result.cable[key], rel=EXACT
    )
    assert result.spine_force_ratio[key] == pytest.approx(spine_n / force_n, rel=EXACT, abs=EXACT)


@pytest.mark.parametrize("length_in", [20.0, 50.0, 80.0])
def test_vertical_spine_in_closed_form(params: RobotParams, length_in: float) -> None:
    """An independent derivation at the vertical (L² = R² + Rb², J_xe rows (−P_i + R ẑ)/L):
    LC = diag(2L²/3Rb², 2L²/3Rb², L²/3R²); eq 4.5 gives R_f = R/Rb for +iβ (= +x: cables 2, 3
    slacken), 2R/Rb for −iβ (cable 1), √3 R/Rb for ±iα, so eq 8.9 gives 3Rb/√(9L² + R²),
    3Rb/√(18L² + 4R²) and √3 Rb/√(5L² + R²). To rounding."""
    r, rb = inch(length_in), params.geometry.base_radius_m
    l2 = r**2 + rb**2
    x = np.array([0.0, 0.0, r])
    lc = lc_matrix(params, x)
    assert lc == pytest.approx(
        np.diag([2 * l2 / (3 * rb**2), 2 * l2 / (3 * rb**2), l2 / (3 * r**2)]), abs=1e-12
    )
    result = power_effectiveness(params, x)
    assert result.cable["+beta"] == pytest.approx(3 * rb / math.sqrt(9 * l2 + r**2), rel=EXACT)
    assert result.cable["-beta"] == pytest.approx(3 * rb / math.sqrt(18 * l2 + 4 * r**2), rel=EXACT)
    for key in ("+alpha", "-alpha"):
        assert result.cable[key] == pytest.approx(
            math.sqrt(3) * rb / math.sqrt(5 * l2 + r**2), rel=EXACT
        )
    assert result.link["+beta"] == pytest.approx(1.0 / math.sqrt(lc[0, 0]), rel=EXACT)


def test_radial_effectiveness_is_nearly_constant_and_lower_for_short_spines() -> None:
    """Fig 8.1: "The effectiveness in the radial direction is approximately constant over the
    workspace, decreasing slightly for short spine lengths." The model: 1/√(i_RᵀLC i_R) =
    √3 R/√(R² + Rb²) exactly, independent of the spine angle — 1.485 at 20 in rising to 1.713
    at 80 in (√3 = 1.732 in the limit). "Approximately constant" is read against the tangential
    directions: the radial spread over the grid (max/min 1.15) stays under 1.2 while every
    tangential one, link or cable, is over 3 (3.6 to 7.5). The link ellipsoid's radial
    semi-axis (1/√ of LC's least eigenvalue; its axis leans off i_R by up to 7°) is up to 5.1%
    larger (20 in, 60°; asserted 6%), within 2% from 40 in."""
    grid = _map()
    r, rb = grid.spine_length_m[:, np.newaxis], PARAMS.geometry.base_radius_m
    closed = math.sqrt(3.0) * r / np.sqrt(r**2 + rb**2)
    for key in ("+radial", "-radial"):
        assert grid.link[key] == pytest.approx(np.broadcast_to(closed, grid.link[key].shape))
    radial = grid.link["+radial"]
    assert np.all(np.diff(radial, axis=0) > 0.0)  # lower for short spines
    assert radial.max() / radial.min() < 1.2
    for key in TANGENTIAL:
        assert grid.link[key].max() / grid.link[key].min() > 3.0
        assert grid.cable[key].max() / grid.cable[key].min() > 3.0
    semi_axis = 1.0 / np.sqrt(grid.axes.values[..., 0])
    assert semi_axis == pytest.approx(radial, rel=0.06)
    from40 = grid.spine_length_m >= inch(40.0) - 1e-9
    assert semi_axis[from40] == pytest.approx(radial[from40], rel=0.02)


def test_tangential_effectiveness_falls_with_spine_length_as_1_over_length() -> None:
    """Fig 8.1: tangential effectiveness "decreases with increasing spine length" (iβ, and iα
    "also decreases with increasing spine length"). Strictly, at every angle, in both cases and
    all four tangential directions. Eq 8.10: geometry makes it "inversely proportional to the
    spine length": the log-log slope over 40–80 in is −0.89 to −1.21 (asserted within ±0.25 of
    −1; the beam model of eq 8.10 is asymptotic)."""
    grid = _map()
    long = grid.spine_length_m >= inch(40.0) - 1e-9
    for case in (grid.link, grid.cable):
        for key in TANGENTIAL:
            assert np.all(np.diff(case[key], axis=0) < 0.0), key
            for j in range(len(grid.spine_angle_rad)):
                slope = log_log_slope(grid.spine_length_m[long], case[key][long, j])
                assert slope == pytest.approx(-1.0, abs=0.25), (key, j)


def test_beta_effectiveness_falls_with_spine_angle() -> None:
    """Fig 8.1: "The effectiveness in the iβ tangential direction decreases with increasing ...
    spine angle." Read as the whole 0–60° sweep: the link case ends lower at every length (by
    16% at 20 in to 46% at 80 in) and falls monotonically from 20° on; the cable case's −iβ
    falls monotonically everywhere, its +iβ ends lower for spines of 30 in and more (at 20 in
    it rises to 0.579 at 40° and ends at 0.510, above its 0.495 at 0°). Near the vertical the
    link case first rises slightly (≤ 5%, see the xfail below)."""
    grid = _map()
    link, from20 = grid.link["+beta"], grid.spine_angle_rad >= math.radians(20.0) - 1e-9
    assert np.all(link[:, -1] < link[:, 0])
    assert np.all(np.diff(link[:, from20], axis=1) < 0.0)
    assert np.all(link.max(axis=1) / link[:, 0] < 1.05)
    assert np.all(np.diff(grid.cable["-beta"], axis=1) < 0.0)
    from30 = grid.spine_length_m >= inch(30.0) - 1e-9
    assert np.all(grid.cable["+beta"][from30, -1] < grid.cable["+beta"][from30, 0])


@pytest.mark.xfail(
    strict=True,
    reason="fig 8.1 read as a fall at every step of spine angle: near the vertical the model's "
    "iβ effectiveness first rises — link 0.352 → 0.356 from 0° to 10° at 40 in (up to +5% at "
    "20 in, peak at 20°), cable +iβ 0.495 → 0.579 from 0° to 40° at 20 in",
)
def test_beta_effectiveness_falls_at_every_step_of_spine_angle() -> None:
    """Fig 8.1, the strict reading: monotone in spine angle at every length, both cases."""
    grid = _map()
    for case in (grid.link, grid.cable):
        for key in ("+beta", "-beta"):
            assert np.all(np.diff(case[key], axis=1) < 0.0)


def test_alpha_effectiveness_is_hardly_affected_by_spine_angle() -> None:
    """Ch 8: "In the iα direction which is not shown in fig 8.1, the effectiveness ... is
    unaffected by spine angle." Read as: over 0–60° it changes by less than the ±25% allowed a
    value read off a plot (link −15% at 20 in to −6% at 80 in; cable −6% to −2%), and, for
    spines of 30 in and more, by less than half as much as iβ does (link iβ −33% to −46%). At
    20 in the two change alike (−15% and −16%)."""
    grid = _map()
    for case in (grid.link, grid.cable):
        for key in ("+alpha", "-alpha"):
            change = np.abs(case[key][:, -1] / case[key][:, 0] - 1.0)
            assert np.all(change < 0.25), key
    alpha_change = 1.0 - grid.link["+alpha"][:, -1] / grid.link["+alpha"][:, 0]
    beta_change = 1.0 - grid.link["+beta"][:, -1] / grid.link["+beta"][:, 0]
    from30 = grid.spine_length_m >= inch(30.0) - 1e-9
    assert np.all(alpha_change[from30] < 0.5 * beta_change[from30])


def test_cable_case_against_link_case() -> None:
    """Fig 8.1: "In the retracting radial direction the two cases are the same" (R_f = 0: no
    spine force, to rounding) "while in the extending radial direction the cable case appears
    better than the link case" — there the spine does it all (R_f = 1, ABC = (Km/Ks)²): Ks/Km
    = 3 against the link's 1.49–1.71. "In the tangential directions the cable case is always
    less effective" — at every grid point, ±iβ and ±iα (its ratio to the link case is 0.27 for
    −iβ at 20 in, 60° to 0.97 for +iβ there). The asymmetry of the cable
    case: ±iα agree (the base angle 0 plane mirrors winches 2 and 3), ±iβ do not (winch 1
    alone against winches 2 and 3: +iβ/−iβ = 1.47 at the vertical, 20 in)."""
    grid = _map()
    assert grid.cable["-radial"] == pytest.approx(grid.link["-radial"], rel=EXACT)
    assert grid.spine_force_ratio["-radial"] == pytest.approx(0.0 * grid.link["-radial"], abs=EXACT)
    assert grid.cable["+radial"] == pytest.approx(
        np.full_like(grid.link["+radial"], SPINE_CONSTANT_RATIO), rel=EXACT
    )
    assert np.all(grid.cable["+radial"] > grid.link["+radial"])
    for key in TANGENTIAL:
        assert np.all(grid.cable[key] < grid.link[key]), key
    assert grid.cable["+alpha"] == pytest.approx(grid.cable["-alpha"], rel=EXACT)
    assert grid.cable["+beta"][0, 0] / grid.cable["-beta"][0, 0] == pytest.approx(1.47, abs=0.01)


@pytest.mark.xfail(
    strict=True,
    reason="ch 8: 'The value of Ks was chosen arbitrarily to match effectiveness in the radial "
    "direction at large extensions' — with eq 8.9's Ks = 3 Kw the cable case's outward radial "
    "effectiveness is Ks/Km = 3.0 against the link case's 1.713 at 80 in (+75%); eq 8.12's "
    "three-motor spine (Ks = √3 Kw) is the one that matches (1.732, +1.1%; "
    "test_three_motor_spine_matches_the_radial_link_case)",
)
def test_eq_8_9_spine_constant_matches_the_radial_link_case() -> None:
    """Ch 8, on Ks: matched to the link case's radial effectiveness at 80 in (within 5%)."""
    grid = _map()
    assert grid.cable["+radial"][-1] == pytest.approx(grid.link["+radial"][-1], rel=0.05)


def test_three_motor_spine_matches_the_radial_link_case() -> None:
    """With eq 8.12's spine (three cable motors sharing the force, Ks = √3 Kw) the outward
    radial cable case, √3 = 1.732, is within 1.1% of the link case at 80 in (1.713): the match
    the thesis attributes to its choice of Ks (asserted to 2%)."""
    grid = _map(THREE_MOTOR_SPINE_RATIO)
    assert grid.cable["+radial"][-1] == pytest.approx(grid.link["+radial"][-1], rel=0.02)


def test_eq_8_12_constant_spine_force_costs_twice_the_spine_power() -> None:
    """Eqs 8.11–8.12: unloaded, with the spine force F_s from three motors like the cable motors
    and LC's radial eigenvalue "approaching 1/3" for long spines, P_t = 2/3·F_s²/Km² — "twice
    that of just the spine alone". The model: P_t·Km²/F_s² = i_RᵀLC i_R + 1/3 = 2/3 + Rb²/3R²
    exactly (any angle), 0.674 at 80 in (1.1% over 2/3, asserted to 2%), the cable share
    1 + (Rb/R)² times the spine's; LC's least eigenvalue at 80 in is 0.338–0.341 (1/3 to 2.2%,
    asserted to 3%). "For short spine lengths the power consumption ... gets larger": 0.787 at
    20 in, rising monotonically as the spine shortens."""
    grid = _map()
    r, rb = grid.spine_length_m[:, np.newaxis], PARAMS.geometry.base_radius_m
    closed = 2.0 / 3.0 + rb**2 / (3.0 * r**2)
    assert grid.spine_power_ratio == pytest.approx(
        np.broadcast_to(closed, grid.link["+beta"].shape)
    )
    assert grid.spine_power_ratio[-1] == pytest.approx(np.full(7, LONG_SPINE_POWER_RATIO), rel=0.02)
    radial_eigenvalue = grid.axes.values[-1, :, 0]
    assert radial_eigenvalue == pytest.approx(np.full(7, RADIAL_EIGENVALUE_LIMIT), rel=0.03)
    assert np.all(np.diff(grid.spine_power_ratio, axis=0) < 0.0)
    x = endpoint_from_spherical(inch(80.0), math.radians(30.0), 0.0)
    assert spine_power_ratio(PARAMS, x) == pytest.approx(grid.spine_power_ratio[-1, 3], rel=EXACT)


def test_map_agrees_with_the_pose_function() -> None:
    """The vectorised grid against :func:`power_effectiveness` pose by pose (to rounding)."""
    grid = effectiveness_map(
        PARAMS, spine_length_m=[0.7, 1.9], spine_angle_rad=[0.2, 0.9], base_angle_rad=1.1
    )
    for i, r in enumerate(grid.spine_length_m):
        for j, beta in enumerate(grid.spine_angle_rad):
            pose = power_effectiveness(PARAMS, endpoint_from_spherical(r, beta, 1.1))
            for key in SIGNED_DIRECTIONS:
                assert grid.link[key][i, j] == pytest.approx(pose.link[key], rel=EXACT)
                assert grid.cable[key][i, j] == pytest.approx(pose.cable[key], rel=EXACT)
            assert grid.axes.values[i, j] == pytest.approx(pose.axes.values, rel=EXACT)
            assert grid.axes.vectors[i, j] == pytest.approx(pose.axes.vectors, abs=1e-9)


def test_frame_is_right_handed_and_defined_at_the_vertical() -> None:
    """The directions of the module docstring: unit, orthogonal, i_R × i_β = i_α; at the
    vertical i_β = +x and i_α = +y, also for −0.0 coordinates."""
    x = np.array([[0.3, -0.2, 1.5], [0.0, 0.0, 1.0], [-0.0, -0.0, 2.0]])
    frame = spine_frame(x)
    r, b, a = frame["radial"], frame["beta"], frame["alpha"]
    assert np.cross(r, b) == pytest.approx(a)
    assert np.einsum("ij,ij->i", r, b) == pytest.approx(np.zeros(3), abs=1e-15)
    assert b[1:] == pytest.approx(np.array([[1.0, 0.0, 0.0]] * 2))
    assert a[1:] == pytest.approx(np.array([[0.0, 1.0, 0.0]] * 2))
    assert r[0] == pytest.approx(x[0] / np.linalg.norm(x[0]))
    assert b[0][2] < 0.0  # toward increasing spine angle: down and out
