"""The chapter 4 "Results" list, reproduced over the workspace (figs 4.2–4.6).

The thesis' figures are plots of the worst tension and minimum spine force against spine length
(2–8 ft) for spine angles to 60°, worst over the base angle. Values read off plots carry a
±25% tolerance (``READ_OFF_PLOT``). Where the model lands is stated in each docstring. The
thesis' numbers live in ``sim.statics_map`` (with their citations), shared with ``spar report``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.fits import line_r_squared
from sim.params import RobotParams
from sim.statics import LoadCase
from sim.statics_map import (
    BALANCE_ROD_EXTENSION_M,
    BALANCE_TENSION_MAX_N,
    COUNTERBALANCE_SPINE_FORCE_REDUCTION_N,
    COUNTERBALANCE_TENSION_REDUCTION_N,
    DESIGN_SPINE_FORCE_N,
    DESIGN_TENSION_N,
    FIGURE_4_ANGLES_RAD,
    FIGURE_4_LENGTHS_M,
    LOADED_DESIGN_REACH_M,
    PASSIVE_LOADED_REACH_M,
    PASSIVE_SPINE_FORCE_N,
    PRELIMINARY_MIN_SPINE_FORCE_N,
    PRELIMINARY_SPINE_ANGLE_RAD,
    PRELIMINARY_SPINE_LENGTH_RB,
    PRELIMINARY_TENSION_N,
    READ_OFF_PLOT,
    ZERO_G_FROM_LENGTH_M,
    ZERO_G_MAX_TENSION_N,
    StaticsMap,
    spine_force_reach_m,
    statics_map,
)
from sim.units import foot, lbm
from tests.conftest import PARAMS

pytestmark = pytest.mark.reference

LENGTHS_M = np.array(FIGURE_4_LENGTHS_M)
ANGLES_RAD = np.array(FIGURE_4_ANGLES_RAD)
UNLOADED = LoadCase()
LOADED = LoadCase(load_mass_kg=PARAMS.masses.design_load_kg)  # the 1 lbm design load (ch 2)
UNLOADED_NO_CB = LoadCase(counterbalance=False)
LOADED_NO_CB = LoadCase(load_mass_kg=PARAMS.masses.design_load_kg, counterbalance=False)


def _map(params: RobotParams, case: LoadCase, spine_force_n: float | None = None) -> StaticsMap:
    return statics_map(
        params,
        case,
        spine_length_m=LENGTHS_M,
        spine_angle_rad=ANGLES_RAD,
        spine_force_n=spine_force_n,
    )


def _at(grid: StaticsMap, values: np.ndarray, length_m: float, angle_deg: float) -> float:
    i = int(np.argmin(np.abs(grid.spine_length_m - length_m)))
    j = int(np.argmin(np.abs(grid.spine_angle_rad - math.radians(angle_deg))))
    return float(values[i, j])


def test_item1_uncounterbalanced_tension_grows_linearly_with_length(params: RobotParams) -> None:
    """Item 1: "The uncounterbalanced spine has a linear relationship between cable tension and
    both spine length and spine angle." Against length a line fits to R² = 0.99998 (asserted
    ≥ 0.999). Against angle the tension rises at every step; it grows faster than linearly
    (roughly as tan β: at 30° it is 32% of the 60° value, a line would give 50%), which the
    note reports."""
    for case in (UNLOADED_NO_CB, LOADED_NO_CB):
        grid = _map(params, case)
        for j in (6, 12):  # 30° and 60°
            assert line_r_squared(grid.spine_length_m, grid.max_tension_n[:, j]) >= 0.999
        assert np.all(np.diff(grid.max_tension_n[:, 1:], axis=1) > 0.0)


def test_item1_counterbalanced_tension_is_least_where_the_spine_balances(
    params: RobotParams,
) -> None:
    """Item 1: the counterbalanced spine "shows a minimum at the spine length where the spine is
    counterbalanced" — 58 in unloaded (20 in of rod extension). Lands on the grid point nearest
    58 in at every angle above 0°, with the tension there close to zero."""
    grid = _map(params, UNLOADED)
    balance = params.geometry.spine_length_min_m + BALANCE_ROD_EXTENSION_M
    nearest = int(np.argmin(np.abs(grid.spine_length_m - balance)))
    for j in range(1, len(ANGLES_RAD)):
        assert int(np.argmin(grid.max_tension_n[:, j])) == nearest
    assert _at(grid, grid.max_tension_n, balance, 60.0) < BALANCE_TENSION_MAX_N


def test_item2_counterbalance_reduces_loaded_tension_by_15_lbf(params: RobotParams) -> None:
    """Item 2: "For the minimum spine force cases at a spine angle of 60 degrees the tension
    reductions are approximately 15 lbf loaded" — at 8 ft, the figures' far end: 15.6 lbf."""
    without, with_cb = _map(params, LOADED_NO_CB), _map(params, LOADED)
    reduction = _at(without, without.max_tension_n, foot(8), 60) - _at(
        with_cb, with_cb.max_tension_n, foot(8), 60
    )
    assert reduction == pytest.approx(
        COUNTERBALANCE_TENSION_REDUCTION_N["loaded"], rel=READ_OFF_PLOT
    )


@pytest.mark.xfail(
    strict=True,
    reason="thesis ch 4 item 2 states ≈30 lbf unloaded; the model gives 15.7 lbf, the same as "
    "loaded, because the counterweight's effect on the statics does not depend on the load "
    "(see test_counterbalance_effect_does_not_depend_on_the_load); reported in the issue note",
)
def test_item2_counterbalance_reduces_unloaded_tension_by_30_lbf(params: RobotParams) -> None:
    """Item 2: "... and 30 lbf unloaded" (8 ft, 60°)."""
    without, with_cb = _map(params, UNLOADED_NO_CB), _map(params, UNLOADED)
    reduction = _at(without, without.max_tension_n, foot(8), 60) - _at(
        with_cb, with_cb.max_tension_n, foot(8), 60
    )
    assert reduction == pytest.approx(
        COUNTERBALANCE_TENSION_REDUCTION_N["unloaded"], rel=READ_OFF_PLOT
    )


def test_counterbalance_effect_does_not_depend_on_the_load(params: RobotParams) -> None:
    """Why item 2's two figures cannot both hold: statics is linear in the loads, so while the
    same cable is the one that goes slack, removing the counterweight changes the minimum-force
    tensions by the same amount with or without the load (to 1% here)."""
    unloaded = _map(params, UNLOADED_NO_CB).max_tension_n - _map(params, UNLOADED).max_tension_n
    loaded = _map(params, LOADED_NO_CB).max_tension_n - _map(params, LOADED).max_tension_n
    assert loaded[-1, -1] == pytest.approx(unloaded[-1, -1], rel=0.01)


def test_item3_counterbalance_reduces_spine_force_by_25_lbf(params: RobotParams) -> None:
    """Item 3: "Maximum spine force is reduced by the counterbalance. For both the loaded and
    unloaded case the difference is about 25 lbf." Lands at 26.0 lbf both (8 ft, 60°)."""
    for with_cb, without in ((UNLOADED, UNLOADED_NO_CB), (LOADED, LOADED_NO_CB)):
        reduction = (
            _map(params, without).min_spine_force_n.max()
            - _map(params, with_cb).min_spine_force_n.max()
        )
        assert reduction == pytest.approx(COUNTERBALANCE_SPINE_FORCE_REDUCTION_N, rel=READ_OFF_PLOT)


def test_item4_passive_25_lbf_holds_the_unloaded_workspace(params: RobotParams) -> None:
    """Item 4: "A constant passive spine force of 25 lb will work over the entire work space for
    the unloaded case" — the largest unloaded minimum spine force is 17.4 lbf."""
    grid = _map(params, UNLOADED, spine_force_n=PASSIVE_SPINE_FORCE_N)
    assert grid.taut is not None
    assert bool(grid.taut.all())


def test_item4_passive_25_lbf_fails_loaded_only_beyond_5_ft_at_60_deg(params: RobotParams) -> None:
    """Item 4: "... and over all but extensions over 5 feet at 60 deg spine angle for the loaded
    case". Loaded, 25 lbf holds every angle up to 5 ft; at 60° the minimum spine force passes
    25 lbf at 5.5 ft (asserted between 5 ft and 5 ft + 25%) and beyond it a cable goes slack."""
    grid = _map(params, LOADED, spine_force_n=PASSIVE_SPINE_FORCE_N)
    assert grid.taut is not None
    assert bool(grid.taut[grid.spine_length_m <= PASSIVE_LOADED_REACH_M + 1e-9].all())
    assert not bool(grid.taut[grid.spine_length_m >= LOADED_DESIGN_REACH_M - 1e-9, -1].any())

    crossing = spine_force_reach_m(
        params,
        LOADED,
        PASSIVE_SPINE_FORCE_N,
        spine_angle_rad=math.radians(60.0),
        low_m=foot(4.0),
        high_m=foot(8.0),
    )
    assert crossing is not None
    assert PASSIVE_LOADED_REACH_M <= crossing <= PASSIVE_LOADED_REACH_M * (1.0 + READ_OFF_PLOT)


def test_item5_design_figures(params: RobotParams) -> None:
    """Item 5: "The design cable tension will be 10 lb for the unloaded case and 15 lb for the
    loaded case. The design spine force is 30 lbf." Read as the worst case over the envelope
    the robot is designed for: unloaded, the whole 2–8 ft × 60° workspace (10.0 lbf); loaded,
    the workspace item 4 leaves it, out to 6 ft at 60° (17.4 lbf tension, 29.7 lbf spine
    force)."""
    unloaded = _map(params, UNLOADED)
    assert unloaded.max_tension_n.max() == pytest.approx(
        DESIGN_TENSION_N["unloaded"], rel=READ_OFF_PLOT
    )
    loaded = _map(params, LOADED)
    envelope = loaded.spine_length_m <= LOADED_DESIGN_REACH_M + 1e-9
    assert loaded.max_tension_n[envelope].max() == pytest.approx(
        DESIGN_TENSION_N["loaded"], rel=READ_OFF_PLOT
    )
    assert loaded.min_spine_force_n[envelope].max() == pytest.approx(
        DESIGN_SPINE_FORCE_N, rel=READ_OFF_PLOT
    )


def test_item6_zero_gravity_25_lbf_keeps_tensions_under_10_lbf_above_3_ft(
    params: RobotParams,
) -> None:
    """Item 6 (fig 4.6): "For a spine force of 25 lbf and spine lengths above 3 feet the maximum
    tensions are below 10 lbf for all spine angles." Lands at 10.8 lbf at 3 ft, falling to
    9.25 lbf at 8 ft (below 10 lbf from 4.6 ft on)."""
    grid = _map(params, LoadCase.weightless(), spine_force_n=PASSIVE_SPINE_FORCE_N)
    above_3_ft = grid.spine_length_m >= ZERO_G_FROM_LENGTH_M - 1e-9
    worst = grid.max_tension_n[above_3_ft].max()
    assert worst <= ZERO_G_MAX_TENSION_N * (1.0 + READ_OFF_PLOT)
    assert grid.taut is not None
    assert bool(grid.taut.all())


def test_item6_zero_gravity_tension_ignores_counterbalance_and_load(params: RobotParams) -> None:
    """Item 6: in zero gravity "cable tension is also independent of the counterbalance and load
    mass at the endpoint"."""
    bare = _map(params, LoadCase.weightless(), spine_force_n=PASSIVE_SPINE_FORCE_N).max_tension_n
    loaded = _map(
        params, LoadCase.weightless(load_mass_kg=lbm(1.0)), spine_force_n=PASSIVE_SPINE_FORCE_N
    ).max_tension_n
    np.testing.assert_array_equal(bare, loaded)


def _preliminary(params: RobotParams, mass_lbm: float) -> StaticsMap:
    case = LoadCase(load_mass_kg=lbm(mass_lbm), spine_gravity=False, counterbalance=False)
    return statics_map(
        params,
        case,
        spine_length_m=[PRELIMINARY_SPINE_LENGTH_RB * params.geometry.base_radius_m],
        spine_angle_rad=[PRELIMINARY_SPINE_ANGLE_RAD],
    )


def test_chapter2_preliminary_spine_forces(params: RobotParams) -> None:
    """Ch 2 "Counterbalance": a massless spine of normalized length 8 at 60° with the 1 lbm load
    needs "a minimum spine force of 30 lbf"; with 1 lbm more at the endpoint, "60 lbf". Lands at
    29.7 and 59.4 lbf."""
    for mass_lbm, expected_n in PRELIMINARY_MIN_SPINE_FORCE_N.items():
        grid = _preliminary(params, mass_lbm)
        assert float(grid.min_spine_force_n[0, 0]) == pytest.approx(expected_n, rel=READ_OFF_PLOT)


@pytest.mark.xfail(
    strict=True,
    reason="ch 2 prints 10 and 20 lbf of cable tension beside its 30 and 60 lbf spine forces; "
    "the statics that reproduce those spine forces give 17.6 and 35.1 lbf; reported in the note",
)
def test_chapter2_preliminary_cable_tensions(params: RobotParams) -> None:
    """Ch 2 "Counterbalance": the same two cases need a "maximum cable tension of 10 lbf" and
    "20 lbf cable tension"."""
    for mass_lbm, expected_n in PRELIMINARY_TENSION_N.items():
        grid = _preliminary(params, mass_lbm)
        assert float(grid.max_tension_n[0, 0]) == pytest.approx(expected_n, rel=READ_OFF_PLOT)
