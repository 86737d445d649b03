"""Relative endpoint compliance, chapter 8 (eqs 8.14–8.17, figs 8.2–8.3).

Figs 8.2–8.3's conditions: zero base angle, base radius 12 in, spine lengths 20–80 in, spine
angles 0–60° (here every 10 in and 10°, ``sim.effectiveness.FIGURE_8_*``). Relative compliance
in a direction is Ka·deflection/force, both along it (dᵀ LC d); relative stiffness is its
inverse. The thesis states the results in words; each test says how a word is read, what the
model gives, and why its tolerance. The xfail tests are the thesis' words that the model does
not bear out, with the measured numbers.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from sim.compliance import (
    ComplianceMap,
    compliance_map,
    endpoint_deflection,
    relative_compliance,
)
from sim.effectiveness import effectiveness_map, spine_frame
from sim.fits import at_or_above, line_r_squared, log_log_slope
from sim.kinematics import (
    cable_lengths,
    endpoint_from_cable_lengths,
    endpoint_from_spherical,
)
from sim.params import RobotParams
from sim.statics import LoadCase, cable_tensions
from sim.units import inch
from tests.conftest import PARAMS

pytestmark = pytest.mark.reference

EXACT = 1e-9
"""Relative tolerance for identities that hold to rounding."""
LINEAR_FIT = 0.99
"""r² a straight-line fit must reach for a dependence to be called linear (or quadratic, as a
line in β²): over 7 points, a clear curve falls well below it (0.63–0.97 here)."""
READ_OFF_PLOT = 0.25
"""Relative tolerance on a value read off one of the thesis' plots, as for chapter 4."""
KA_N_M = 1.0e6
"""An actuator stiffness for the deflection check (any value: compliance is relative to it)."""


@functools.cache
def _map() -> ComplianceMap:
    return compliance_map(PARAMS)


@pytest.mark.parametrize(
    ("length_in", "angle_deg", "base_deg"),
    [(25.0, 10.0, 0.0), (60.0, 45.0, 0.0), (80.0, 60.0, 200)],
)
@pytest.mark.parametrize("name", ["radial", "beta", "alpha"])
def test_deflection_is_lc_times_the_load_over_ka(
    params: RobotParams, length_in: float, angle_deg: float, base_deg: float, name: str
) -> None:
    """Eqs 8.14–8.15 from their parts: the statics tensions (``sim.statics``, a 25 N spine force
    and a 10 N load along the direction), each cable stretched by t/Ka, the endpoint found from
    the stretched lengths (Appendix 3.2) — against δx = LC(F_s i_R + f_env)/Ka. The stretch is
    at most 5e-5 of a cable's length, so the linearisation is good to ~1e-4 (asserted 1e-3).
    With no spine force, Ka·(d·δx)/|F| is the relative compliance dᵀLCd of eq 8.17 (to
    rounding)."""
    rb = params.geometry.base_radius_m
    x = endpoint_from_spherical(inch(length_in), math.radians(angle_deg), math.radians(base_deg))
    d = spine_frame(x)[name]
    load = 10.0 * d
    case = LoadCase(
        external_force_n=(float(load[0]), float(load[1]), float(load[2])),
        spine_gravity=False,
        load_gravity=False,
        counterbalance=False,
    )
    stretched = cable_lengths(x, rb) + cable_tensions(params, x, 25.0, case) / KA_N_M
    moved = endpoint_from_cable_lengths(stretched, rb) - x
    linear = endpoint_deflection(params, x, load, actuator_stiffness_n_m=KA_N_M, spine_force_n=25.0)
    assert moved == pytest.approx(linear, rel=1e-3, abs=1e-3 * float(np.linalg.norm(linear)))
    alone = endpoint_deflection(params, x, load, actuator_stiffness_n_m=KA_N_M)
    relative = KA_N_M * float(d @ alone) / 10.0
    assert relative == pytest.approx(relative_compliance(params, x).directional[name], rel=EXACT)


def test_compliance_ellipsoids_are_the_power_ellipsoids_inverted() -> None:
    """Ch 8: compliance ellipsoids "show the opposite orientation as the ones in power analysis
    ... the magnitudes are related by the inverse of the square roots of the eigenvalues of LC":
    the same eigenvectors, link effectiveness = 1/√(relative compliance) in every direction."""
    grid, power = _map(), effectiveness_map(PARAMS)
    assert grid.axes.values == pytest.approx(power.axes.values, rel=EXACT)
    assert grid.axes.vectors == pytest.approx(power.axes.vectors, abs=1e-12)
    for name in ("radial", "beta", "alpha"):
        effectiveness = power.link[f"+{name}"]
        assert effectiveness == pytest.approx(1.0 / np.sqrt(grid.directional[name]), rel=EXACT)


def test_stiffest_radially_with_a_fairly_constant_radial_compliance() -> None:
    """Fig 8.2: "the manipulator is much stiffer in the radial direction than the tangential
    direction. The radial stiffness is fairly constant over the workspace." The model: radial
    relative compliance (1 + (Rb/R)²)/3 exactly, independent of the spine angle, 0.453 at 20 in
    to 0.341 at 80 in; each tangential one is 5.1 to 100 times it (asserted ≥ 5). LC's least
    compliant axis lies within 6.7° of i_R (20 in, 60°; asserted 7°), within 1.6° from 40 in
    (asserted 2°)."""
    grid = _map()
    r, rb = grid.spine_length_m[:, np.newaxis], PARAMS.geometry.base_radius_m
    radial = grid.directional["radial"]
    assert radial == pytest.approx(np.broadcast_to((1.0 + (rb / r) ** 2) / 3.0, radial.shape))
    for name in ("beta", "alpha"):
        assert np.all(grid.directional[name] >= 5.0 * radial)
    beta = grid.spine_angle_rad
    i_r = np.stack([np.sin(beta), np.zeros_like(beta), np.cos(beta)], axis=-1)
    cosine = np.abs(np.einsum("ijk,jk->ij", grid.axes.vectors[..., :, 0], i_r))
    lean_deg = np.degrees(np.arccos(np.clip(cosine, 0.0, 1.0)))
    assert lean_deg.max() < 7.0
    assert lean_deg[at_or_above(grid.spine_length_m, inch(40.0))].max() < 2.0


def test_beta_compliance_grows_as_the_square_of_spine_length() -> None:
    """Fig 8.3, what the model gives: the iβ relative compliance grows roughly as R², so the
    stiffness falls as 1/R². At the vertical it is 2(R² + Rb²)/(3Rb²) exactly (the tangential
    force needs tensions ∝ L/Rb); over 20–80 in the log-log slope is 1.81 at 0° to 2.41 at 60°
    (asserted 1.7–2.5), rising with the angle."""
    grid = _map()
    r, rb = grid.spine_length_m, PARAMS.geometry.base_radius_m
    beta = grid.directional["beta"]
    assert beta[:, 0] == pytest.approx(2.0 * (r**2 + rb**2) / (3.0 * rb**2), rel=EXACT)
    slopes = [log_log_slope(r, beta[:, j]) for j in range(beta.shape[1])]
    assert all(1.7 < s < 2.5 for s in slopes)
    assert np.all(np.diff(slopes) > 0.0)


@pytest.mark.xfail(
    strict=True,
    reason="fig 8.3: 'The tangential stiffness in the iβ direction decreases linearly with "
    "increasing spine length' — the model's iβ stiffness goes as ~1/R² (log-log slope −1.81 to "
    "−2.41 over 20–80 in): a line in R fits it to r² = 0.63–0.78 only, and the compliance "
    "to r² = 0.963–0.971 (below the 0.99 asked of a line)",
)
def test_beta_stiffness_falls_linearly_with_spine_length() -> None:
    """Fig 8.3 as stated: iβ stiffness (or, read loosely, compliance) linear in spine length at
    every angle (straight-line fit r² ≥ ``LINEAR_FIT``)."""
    grid = _map()
    r, beta = grid.spine_length_m, grid.directional["beta"]
    for j in range(beta.shape[1]):
        stiffness_linear = line_r_squared(r, 1.0 / beta[:, j]) >= LINEAR_FIT
        compliance_linear = line_r_squared(r, beta[:, j]) >= LINEAR_FIT
        assert stiffness_linear or compliance_linear


def test_beta_stiffness_falls_quadratically_with_spine_angle() -> None:
    """Fig 8.3: iβ stiffness "decreases ... quadratically with increasing spine angle". For
    spines of 40 in and more (the test robot's reach starts at 38 in) the iβ stiffness is a
    downward parabola in β: a line in β² fits it to r² = 0.9917–0.9973 (asserted ≥ 0.99),
    falling by 63% (40 in) to 71% (80 in) at 60°. The compliance itself is not quadratic (a
    line in β² fits it to r² = 0.91–0.93): it grows faster, roughly as 1/(1 − cβ²)."""
    grid = _map()
    stiffness = 1.0 / grid.directional["beta"]
    beta2 = grid.spine_angle_rad**2
    for i in np.flatnonzero(at_or_above(grid.spine_length_m, inch(40.0))):
        assert line_r_squared(beta2, stiffness[i]) >= LINEAR_FIT
        assert np.polyfit(beta2, stiffness[i], 1)[0] < 0.0
        assert 0.6 < 1.0 - stiffness[i, -1] / stiffness[i, 0] < 0.75


@pytest.mark.xfail(
    strict=True,
    reason="fig 8.3 over its whole 20–80 in: at short spines the iβ stiffness first rises "
    "with spine angle (+9% from 0° to 20° at 20 in) before it falls, and a line in β² fits it "
    "to r² = 0.77 at 20 in and 0.969 at 30 in (0.99 asked)",
)
def test_beta_stiffness_falls_quadratically_with_spine_angle_at_every_length() -> None:
    """Fig 8.3 as stated, at every spine length of the figure."""
    grid = _map()
    stiffness = 1.0 / grid.directional["beta"]
    beta2 = grid.spine_angle_rad**2
    for i in range(len(grid.spine_length_m)):
        assert line_r_squared(beta2, stiffness[i]) >= LINEAR_FIT


def test_alpha_is_stiffer_than_beta_away_from_the_vertical() -> None:
    """Ch 8: "The manipulator is stiffer in the iα direction (which is not shown) than in the iβ
    direction." The model: equal at the vertical (by symmetry, to rounding); iα the stiffer
    beyond a crossover angle that falls with spine length — 59° at 20 in, 42° at 30 in, 32° at
    40 in, 17° at 80 in (0.1° sweep) — so iα is the stiffer at 60° at every length, and from
    50° on for spines of 30 in and more. Below the crossover iα is the more compliant."""
    grid = _map()
    alpha, beta = grid.directional["alpha"], grid.directional["beta"]
    assert alpha[:, 0] == pytest.approx(beta[:, 0], rel=EXACT)
    assert np.all(alpha[:, -1] < beta[:, -1])
    from30 = at_or_above(grid.spine_length_m, inch(30.0))
    from50deg = at_or_above(grid.spine_angle_rad, math.radians(50.0))
    assert np.all(alpha[np.ix_(from30, from50deg)] < beta[np.ix_(from30, from50deg)])


@pytest.mark.xfail(
    strict=True,
    reason="ch 8: iα 'stiffer ... than in the iβ direction' holds only beyond a crossover spine "
    "angle (59° at 20 in to 17° at 80 in); nearer the vertical iα is the more compliant, e.g. "
    "3.37 against 2.79 at 20 in, 50°, and 31.07 against 30.41 at 80 in, 10°",
)
def test_alpha_is_stiffer_than_beta_everywhere_off_the_vertical() -> None:
    """Ch 8 as stated: iα stiffer than iβ at every grid point with β > 0."""
    grid = _map()
    alpha, beta = grid.directional["alpha"], grid.directional["beta"]
    assert np.all(alpha[:, 1:] < beta[:, 1:])


def test_alpha_compliance_changes_little_with_spine_angle() -> None:
    """Ch 8: the iα stiffness "decreases with spine length but is unaffected by spine angle
    since the relative cable angles in this direction do not change greatly". It falls with
    length at every angle; over 0–60° iα compliance rises by +13% (80 in) to +24% (40 in), within
    the ±25% of a value read off a plot from 40 in, and by less than a third of iβ's rise from
    30 in (iβ: +122% at 30 in to +239% at 80 in; iα/iβ 0.25 at 30 in, 0.05 at 80 in)."""
    grid = _map()
    alpha, beta = grid.directional["alpha"], grid.directional["beta"]
    assert np.all(np.diff(alpha, axis=0) > 0.0)
    alpha_rise, beta_rise = alpha[:, -1] / alpha[:, 0] - 1.0, beta[:, -1] / beta[:, 0] - 1.0
    assert np.all(alpha_rise[at_or_above(grid.spine_length_m, inch(40.0))] < READ_OFF_PLOT)
    from30 = at_or_above(grid.spine_length_m, inch(30.0))
    assert np.all(alpha_rise[from30] < beta_rise[from30] / 3.0)


@pytest.mark.xfail(
    strict=True,
    reason="ch 8: iα stiffness 'unaffected by spine angle' read as within ±25% over 0–60° on "
    "the whole figure: iα compliance rises by 38% at 20 in and 30% at 30 in (24% at 40 in, "
    "13% at 80 in); at 20 in iβ rises alike (+42%)",
)
def test_alpha_compliance_is_unaffected_by_spine_angle_at_every_length() -> None:
    """Ch 8 as stated, at every spine length of the figure."""
    alpha = _map().directional["alpha"]
    assert np.all(np.abs(alpha[:, -1] / alpha[:, 0] - 1.0) < READ_OFF_PLOT)
