"""The report's sections on the kinematic, static and linear analyses: ch 3 kinematics and the
workspace, ch 4 statics over the workspace, the ch 6 cable loop and the ch 9 parallel modes.
Each is a ``server.report`` section function ``f(params, out_dir) -> Section``."""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from pathlib import Path

import numpy as np

from server.analyses import loop_document, modes_document, workspace_document
from server.report import Check, Section, Table, at_most, lbf_text, near, percent, save_figure
from sim.fits import line_r_squared
from sim.kinematics import (
    cable_lengths,
    endpoint_from_cable_lengths,
    endpoint_from_spherical,
    jacobian_cable_to_endpoint,
    jacobian_endpoint_to_cable,
)
from sim.params import RobotParams
from sim.statics import LoadCase
from sim.statics_map import StaticsMap, spine_force_reach_m
from sim.units import FOOT_M, INCH_M, LBF_N, inch, lbm

__all__ = ["loop_section", "modes_section", "statics_section", "workspace_section"]

_CH4 = "tests/reference/test_chapter4_statics.py::"
_CH6 = "tests/reference/test_chapter6_loops.py::"
_CH9 = "tests/reference/test_chapter9_modes.py::"
_KIN = "tests/unit/test_kinematics.py::"
_PRESET = "tests/reference/test_preset_provenance.py::"


# --- ch 3 (and ch 5): kinematics and workspace ---------------------------------------------------


def workspace_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 3 kinematics and the workspace (ch 3, Appendices 3.1–3.2, ch 4–5)."""
    from server.plots import plot_statics_map
    from sim.presets import thesis
    from sim.statics_map import FIGURE_4_ANGLES_RAD, FIGURE_4_LENGTHS_M, PASSIVE_SPINE_FORCE_N

    geo = params.geometry
    rb = geo.base_radius_m
    lengths = np.linspace(geo.spine_length_min_m, geo.spine_length_max_m, 13)
    angles = np.linspace(0.0, geo.spine_angle_max_rad, 7)
    alphas = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
    r, beta, alpha = np.meshgrid(lengths, angles, alphas, indexing="ij")
    x = endpoint_from_spherical(r, beta, alpha).reshape(-1, 3)
    cables = cable_lengths(x, rb)
    round_trip = float(np.max(np.abs(endpoint_from_cable_lengths(cables, rb) - x)))
    product = jacobian_endpoint_to_cable(x, rb) @ jacobian_cable_to_endpoint(cables, rb)
    inverse_error = float(np.max(np.abs(product - np.eye(3))))

    # ch 5 "Winch Drums": the cable the 2–8 ft × 60° design workspace needs
    design = np.linspace(0.0, 2.0 * math.pi, 721)
    longest = cable_lengths(
        endpoint_from_spherical(FIGURE_4_LENGTHS_M[-1], FIGURE_4_ANGLES_RAD[-1], design), rb
    )
    shortest = cable_lengths(
        endpoint_from_spherical(FIGURE_4_LENGTHS_M[0], FIGURE_4_ANGLES_RAD[-1], design), rb
    )
    needed = float(longest.max() - shortest.min())
    stated = thesis().geometry.cable_capacity_m

    def inches(value_m: float) -> str:
        return f"{value_m / INCH_M:.2f} in"

    deviation = needed / stated - 1.0
    fits = needed <= geo.cable_capacity_m
    within = abs(deviation) <= 0.005
    checks = [
        at_most(
            "Endpoint from the three cable lengths (Appendix 3.2) inverts the cable lengths "
            f"(eq 3.5) over the workspace ({len(x)} poses)",
            thesis='"The kinematic equations for the 3 DOF robot are easily solvable in all '
            'directions" (conclusion 1)',
            model_value=round_trip,
            limit=1e-9,
            fmt=lambda v: f"{v:.1e} m",
            tolerance="< 1e-9 m",
            test=_KIN + "test_cable_endpoint_round_trip_closed_form",
        ),
        at_most(
            "J_xe · J_xe⁻¹ = I, both in closed form (eq 3.9)",
            thesis='"the Jacobians J_xe and J_xe⁻¹ are inverses" (eq 3.9)',
            model_value=inverse_error,
            limit=1e-9,
            fmt=lambda v: f"{v:.1e}",
            tolerance="largest element of J·J⁻¹ − I < 1e-9",
            test=_KIN + "test_eq_3_9_the_two_cable_jacobians_are_inverses",
        ),
        Check(
            statement="Cable one drum stores for the 2–8 ft × 60° design workspace (longest "
            "less shortest cable), and this robot's drums hold it",
            thesis='"necessary to store 92 inches of cable" (ch 5 "Winch Drums"): '
            + inches(stated),
            model=f"{inches(needed)} needed; the drums store {inches(geo.cable_capacity_m)}",
            tolerance="±0.5% (the thesis rounds up to whole inches); needed ≤ stored",
            matched=within and fits,
            miss=None
            if within and fits
            else "; ".join(
                ([] if within else [f"{100.0 * deviation:+.1f}% (allowed ±0.5%)"])
                + ([] if fits else [f"{inches(needed - geo.cable_capacity_m)} more than stored"])
            ),
            test=_PRESET + "test_92_inches_of_cable_cover_the_2_to_8_ft_design_workspace",
        ),
    ]

    load = params.masses.design_load_kg
    case = LoadCase(load_mass_kg=load)
    _, grid = workspace_document(
        params,
        case,
        spine_length_m=lengths,
        spine_angle_rad=angles,
        spine_force_n=PASSIVE_SPINE_FORCE_N,
    )
    figure = save_figure(
        out_dir,
        "workspace_loaded_passive.png",
        lambda path: plot_statics_map(
            grid,
            path,
            title=f"{params.name}: its workspace, {load:g} kg design load, "
            f"{PASSIVE_SPINE_FORCE_N / LBF_N:g} lbf passive spine",
        ),
    )
    assert grid.taut is not None
    taut_share = float(grid.taut.mean())

    reference = thesis().geometry
    rows = []
    for label, key, unit in (
        ("base radius Rb", "base_radius_m", "in"),
        ("shortest spine R", "spine_length_min_m", "in"),
        ("longest spine R", "spine_length_max_m", "in"),
        ("spine angle limit β", "spine_angle_max_rad", "°"),
        ("cable per drum", "cable_capacity_m", "in"),
    ):
        mine, theirs = getattr(geo, key), getattr(reference, key)
        scale = (lambda v: math.degrees(v)) if unit == "°" else (lambda v: v / INCH_M)
        rows.append(
            (
                label,
                f"{scale(theirs):.4g} {unit}",
                f"{scale(mine):.4g} {unit}",
                "same" if math.isclose(mine, theirs, rel_tol=1e-12) else "changed",
            )
        )
    return Section(
        title="Kinematics and workspace",
        thesis_ref="ch 3 (eqs 3.1–3.9, Appendices 3.1–3.2), ch 5 “Winch Drums”, ch 11",
        checks=checks,
        figures=[figure],
        table=Table(
            caption="The workspace limits of this robot against the thesis' test robot (the "
            "thesis preset)",
            columns=("limit", "thesis", "this robot", ""),
            rows=tuple(rows),
        ),
        notes=[
            f"Over this robot's own workspace ({lengths[0]:.3f}–{lengths[-1]:.3f} m, β to "
            f"{math.degrees(angles[-1]):.0f}°) with the {load:g} kg design load, the "
            f"{PASSIVE_SPINE_FORCE_N / LBF_N:g} lbf passive spine keeps every cable taut at "
            f"{100.0 * taut_share:.0f}% of the grid points (× in the figure: a cable goes slack)."
        ],
    )


# --- ch 4: statics over the workspace -------------------------------------------------------------


def statics_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 4 statics sweeps (figs 4.2–4.6) and the ch 2 preliminary figures."""
    from server.plots import plot_statics_map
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
    )

    design_load = params.masses.design_load_kg
    unloaded, loaded = LoadCase(), LoadCase(load_mass_kg=design_load)
    unloaded_no_cb = LoadCase(counterbalance=False)
    loaded_no_cb = LoadCase(load_mass_kg=design_load, counterbalance=False)

    def sweep(case: LoadCase, spine_force_n: float | None = None) -> StaticsMap:
        return workspace_document(
            params,
            case,
            spine_length_m=FIGURE_4_LENGTHS_M,
            spine_angle_rad=FIGURE_4_ANGLES_RAD,
            spine_force_n=spine_force_n,
        )[1]

    maps = {
        "unloaded": sweep(unloaded),
        "loaded": sweep(loaded),
        "unloaded_no_cb": sweep(unloaded_no_cb),
        "loaded_no_cb": sweep(loaded_no_cb),
    }
    lengths = np.array(FIGURE_4_LENGTHS_M)
    ft = FOOT_M

    def at(grid: StaticsMap, values: np.ndarray, length_m: float, angle_deg: float) -> float:
        i = int(np.argmin(np.abs(grid.spine_length_m - length_m)))
        j = int(np.argmin(np.abs(grid.spine_angle_rad - math.radians(angle_deg))))
        return float(values[i, j])

    checks: list[Check] = []
    # item 1
    r2 = min(
        line_r_squared(lengths, maps[key].max_tension_n[:, j])
        for key in ("unloaded_no_cb", "loaded_no_cb")
        for j in (6, 12)
    )
    rising = all(
        bool(np.all(np.diff(maps[key].max_tension_n[:, 1:], axis=1) > 0.0))
        for key in ("unloaded_no_cb", "loaded_no_cb")
    )
    checks.append(
        Check(
            statement="Item 1: without the counterbalance, max cable tension against spine "
            "length is a line (R² at 30° and 60°, unloaded and loaded)",
            thesis='"a linear relationship between cable tension and both spine length and '
            'spine angle"',
            model=f"least R² = {r2:.5f}",
            tolerance="R² ≥ 0.999",
            matched=r2 >= 0.999,
            miss=None if r2 >= 0.999 else f"R² = {r2:.5f}",
            test=_CH4 + "test_item1_uncounterbalanced_tension_grows_linearly_with_length",
        )
    )
    far = maps["unloaded_no_cb"].max_tension_n[-1]
    checks.append(
        Check(
            statement="Item 1: without the counterbalance, max cable tension rises with spine "
            "angle",
            thesis='"linear ... with spine angle"',
            model=f"rises at every 5° step; at 30° it is {percent(far[6] / far[12])} of the 60° "
            "value (a line through 0 would give 50%: it grows roughly as tan β)",
            tolerance="rises at every step (the linearity itself is not asserted)",
            matched=rising,
            miss=None if rising else "falls somewhere along the angle",
            test=_CH4 + "test_item1_uncounterbalanced_tension_grows_linearly_with_length",
        )
    )
    balance = params.geometry.spine_length_min_m + BALANCE_ROD_EXTENSION_M
    grid = maps["unloaded"]
    nearest = int(np.argmin(np.abs(lengths - balance)))
    minima = [int(np.argmin(grid.max_tension_n[:, j])) for j in range(1, len(FIGURE_4_ANGLES_RAD))]
    at_balance = at(grid, grid.max_tension_n, balance, 60.0)
    least_there = all(m == nearest for m in minima)
    checks.append(
        Check(
            statement="Item 1: counterbalanced and unloaded, max tension is least where the "
            f"spine balances (R = {balance / INCH_M:.0f} in: rod extension "
            f"{BALANCE_ROD_EXTENSION_M / INCH_M:.0f} in)",
            thesis='"shows a minimum at the spine length where the spine is counterbalanced"',
            model=f"least at R = {lengths[minima[-1]] / INCH_M:.0f} in at 60° "
            f"({'every angle' if least_there else 'not every angle'} above 0°), "
            f"{lbf_text(at_balance)} there",
            tolerance="least at the grid length nearest the balance at every angle > 0°; "
            f"under {lbf_text(BALANCE_TENSION_MAX_N)} there",
            matched=least_there and at_balance < BALANCE_TENSION_MAX_N,
            miss=None
            if least_there and at_balance < BALANCE_TENSION_MAX_N
            else "the minimum is elsewhere or the tension there is not near zero",
            test=_CH4 + "test_item1_counterbalanced_tension_is_least_where_the_spine_balances",
        )
    )
    # item 2
    reductions = {
        kind: at(maps[f"{kind}_no_cb"], maps[f"{kind}_no_cb"].max_tension_n, 8 * ft, 60)
        - at(maps[kind], maps[kind].max_tension_n, 8 * ft, 60)
        for kind in ("loaded", "unloaded")
    }
    for kind, test in (
        ("loaded", "test_item2_counterbalance_reduces_loaded_tension_by_15_lbf"),
        ("unloaded", "test_item2_counterbalance_reduces_unloaded_tension_by_30_lbf"),
    ):
        checks.append(
            near(
                f"Item 2: the counterbalance's reduction of max tension, {kind}, at 60° "
                "(minimum spine force, 8 ft)",
                thesis_value=COUNTERBALANCE_TENSION_REDUCTION_N[kind],
                model_value=reductions[kind],
                rel=READ_OFF_PLOT,
                fmt=lbf_text,
                test=_CH4 + test,
                reason="statics is linear in the loads, so removing the counterweight changes "
                "the minimum-force tensions by the same amount with or without the load "
                f"(here {reductions['unloaded'] / LBF_N:.1f} lbf unloaded, "
                f"{reductions['loaded'] / LBF_N:.1f} lbf loaded): the thesis' 15 and 30 lbf "
                "cannot both hold",
            )
        )
    # item 3
    for kind in ("unloaded", "loaded"):
        reduction = (
            maps[f"{kind}_no_cb"].min_spine_force_n.max() - maps[kind].min_spine_force_n.max()
        )
        checks.append(
            near(
                f"Item 3: the counterbalance's reduction of the largest spine force, {kind}",
                thesis_value=COUNTERBALANCE_SPINE_FORCE_REDUCTION_N,
                model_value=float(reduction),
                rel=READ_OFF_PLOT,
                fmt=lbf_text,
                test=_CH4 + "test_item3_counterbalance_reduces_spine_force_by_25_lbf",
            )
        )
    # item 4
    passive_unloaded = sweep(unloaded, PASSIVE_SPINE_FORCE_N)
    passive_loaded = sweep(loaded, PASSIVE_SPINE_FORCE_N)
    assert passive_unloaded.taut is not None
    assert passive_loaded.taut is not None
    everywhere = bool(passive_unloaded.taut.all())
    checks.append(
        Check(
            statement=f"Item 4: a {PASSIVE_SPINE_FORCE_N / LBF_N:g} lbf passive spine keeps "
            "every cable taut over the unloaded 2–8 ft × 60° workspace",
            thesis='"A constant passive spine force of 25 lb will work over the entire work '
            'space for the unloaded case"',
            model=f"largest unloaded minimum spine force "
            f"{lbf_text(float(maps['unloaded'].min_spine_force_n.max()))}; "
            + ("taut everywhere" if everywhere else "a cable goes slack somewhere"),
            tolerance="every grid pose taut at every base angle",
            matched=everywhere,
            miss=None if everywhere else f"slack at {int((~passive_unloaded.taut).sum())} poses",
            test=_CH4 + "test_item4_passive_25_lbf_holds_the_unloaded_workspace",
        )
    )
    holds_short = bool(passive_loaded.taut[lengths <= PASSIVE_LOADED_REACH_M + 1e-9].all())
    slack_long = not bool(passive_loaded.taut[lengths >= LOADED_DESIGN_REACH_M - 1e-9, -1].any())

    crossing = spine_force_reach_m(
        params,
        loaded,
        PASSIVE_SPINE_FORCE_N,
        spine_angle_rad=math.radians(60.0),
        low_m=4 * ft,
        high_m=8 * ft,
    )
    crossing_ok = (
        crossing is not None
        and PASSIVE_LOADED_REACH_M <= crossing <= PASSIVE_LOADED_REACH_M * (1.0 + READ_OFF_PLOT)
    )
    item4 = holds_short and slack_long and crossing_ok
    checks.append(
        Check(
            statement=f"Item 4: loaded, the {PASSIVE_SPINE_FORCE_N / LBF_N:g} lbf passive spine "
            "holds everywhere up to 5 ft, and fails only beyond it at 60°",
            thesis='"... and over all but extensions over 5 feet at 60 deg spine angle for the '
            'loaded case"',
            model=(
                "no crossing between 4 and 8 ft"
                if crossing is None
                else f"the 60° minimum spine force passes it at {crossing / ft:.2f} ft"
            )
            + ("; taut at every angle to 5 ft" if holds_short else "; slack below 5 ft")
            + ("; slack from 6 ft at 60°" if slack_long else "; taut beyond 6 ft at 60°"),
            tolerance="crossing between 5 ft and 5 ft + 25%",
            matched=item4,
            miss=None
            if item4
            else (
                "no crossing"
                if crossing is None
                else f"crossing at {crossing / ft:.2f} ft (allowed 5–6.25 ft)"
            ),
            test=_CH4 + "test_item4_passive_25_lbf_fails_loaded_only_beyond_5_ft_at_60_deg",
        )
    )
    # item 5
    envelope = lengths <= LOADED_DESIGN_REACH_M + 1e-9
    for statement, thesis_value, model_value in (
        (
            "Item 5: design cable tension, unloaded (largest over 2–8 ft × 60°)",
            DESIGN_TENSION_N["unloaded"],
            float(maps["unloaded"].max_tension_n.max()),
        ),
        (
            "Item 5: design cable tension, loaded (largest over the workspace item 4 leaves: "
            "to 6 ft)",
            DESIGN_TENSION_N["loaded"],
            float(maps["loaded"].max_tension_n[envelope].max()),
        ),
        (
            "Item 5: design spine force (loaded, to 6 ft)",
            DESIGN_SPINE_FORCE_N,
            float(maps["loaded"].min_spine_force_n[envelope].max()),
        ),
    ):
        checks.append(
            near(
                statement,
                thesis_value=thesis_value,
                model_value=model_value,
                rel=READ_OFF_PLOT,
                fmt=lbf_text,
                test=_CH4 + "test_item5_design_figures",
            )
        )
    # item 6
    weightless = sweep(LoadCase.weightless(), PASSIVE_SPINE_FORCE_N)
    weightless_loaded = sweep(LoadCase.weightless(load_mass_kg=design_load), PASSIVE_SPINE_FORCE_N)
    above = lengths >= ZERO_G_FROM_LENGTH_M - 1e-9
    assert weightless.taut is not None
    worst = float(weightless.max_tension_n[above].max())
    limit = ZERO_G_MAX_TENSION_N * (1.0 + READ_OFF_PLOT)
    item6 = worst <= limit and bool(weightless.taut.all())
    checks.append(
        Check(
            statement="Item 6 (fig 4.6): zero gravity, 25 lbf spine: largest tension above 3 ft",
            thesis='"For a spine force of 25 lbf and spine lengths above 3 feet the maximum '
            'tensions are below 10 lbf for all spine angles"',
            model=f"{lbf_text(worst)} at 3 ft, falling to "
            f"{lbf_text(float(weightless.max_tension_n[-1].max()))} at 8 ft",
            tolerance="≤ 10 lbf + 25% (read off a plot); every cable taut",
            matched=item6,
            miss=None if item6 else f"{lbf_text(worst - limit)} over {lbf_text(limit)}",
            test=_CH4 + "test_item6_zero_gravity_25_lbf_keeps_tensions_under_10_lbf_above_3_ft",
        )
    )
    same = bool(np.array_equal(weightless.max_tension_n, weightless_loaded.max_tension_n))
    checks.append(
        Check(
            statement="Item 6: in zero gravity the tensions do not depend on the endpoint load",
            thesis='"Cable tension is also independent of the counterbalance and load mass at '
            'the endpoint"',
            model="identical with and without the load" if same else "they differ",
            tolerance="bit for bit",
            matched=same,
            miss=None if same else "the tensions change with the load",
            test=_CH4 + "test_item6_zero_gravity_tension_ignores_counterbalance_and_load",
        )
    )
    # ch 2 "Counterbalance"
    for mass_lbm in PRELIMINARY_MIN_SPINE_FORCE_N:
        case = LoadCase(load_mass_kg=lbm(mass_lbm), spine_gravity=False, counterbalance=False)
        grid = workspace_document(
            params,
            case,
            spine_length_m=[PRELIMINARY_SPINE_LENGTH_RB * params.geometry.base_radius_m],
            spine_angle_rad=[PRELIMINARY_SPINE_ANGLE_RAD],
        )[1]
        where = f"massless spine, 8 Rb at 60°, {mass_lbm:g} lbm at the endpoint"
        checks.append(
            near(
                f"Ch 2: minimum spine force, {where}",
                thesis_value=PRELIMINARY_MIN_SPINE_FORCE_N[mass_lbm],
                model_value=float(grid.min_spine_force_n[0, 0]),
                rel=READ_OFF_PLOT,
                fmt=lbf_text,
                test=_CH4 + "test_chapter2_preliminary_spine_forces",
            )
        )
        checks.append(
            near(
                f"Ch 2: maximum cable tension, {where}",
                thesis_value=PRELIMINARY_TENSION_N[mass_lbm],
                model_value=float(grid.max_tension_n[0, 0]),
                rel=READ_OFF_PLOT,
                fmt=lbf_text,
                test=_CH4 + "test_chapter2_preliminary_cable_tensions",
                reason="the statics that reproduce the passage's spine forces give these "
                "tensions; the thesis' preliminary tensions come from an analysis it does not "
                "print",
            )
        )

    figures = []
    for name, key, title in (
        ("fig4_2.png", "unloaded_no_cb", "fig 4.2: no load, no counterbalance"),
        ("fig4_3.png", "unloaded", "fig 4.3: no load, counterbalanced"),
        ("fig4_4.png", "loaded_no_cb", "fig 4.4: loaded, no counterbalance"),
        ("fig4_5.png", "loaded", "fig 4.5: loaded, counterbalanced"),
    ):
        figures.append(
            save_figure(
                out_dir,
                name,
                functools.partial(plot_statics_map, maps[key], title=f"{params.name}, {title}"),
            )
        )
    figures.append(
        save_figure(
            out_dir,
            "fig4_6.png",
            lambda path: plot_statics_map(
                weightless, path, title=f"{params.name}, fig 4.6: Fs = 25 lbf, no gravity"
            ),
        )
    )
    return Section(
        title="Statics over the workspace",
        thesis_ref="ch 4 “Results”, figs 4.2–4.6; ch 2 “Counterbalance”",
        checks=checks,
        figures=figures,
        notes=[
            f"Grid: spine length 2–8 ft every 3 in × spine angle 0–60° every 5°, worst case over "
            f"120 base angles; loaded means the {design_load:g} kg design load."
        ],
    )


# --- ch 6: the cable loop -----------------------------------------------------------------------


def loop_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 6 loop analysis (figs 6.3, 6.5, 6.6, Appendix 6.1)."""
    from server.plots import plot_loops
    from sim.flexible import cable_position_gain, cable_rate_gain
    from sim.loop_analysis import (
        APPENDIX_6_1_GAIN_TOLERANCE,
        APPENDIX_6_1_POSITION_GAIN_N_M,
        APPENDIX_6_1_RATE_GAIN_N_S_M,
        LOOP_TOLERANCE,
        PD_CLOSED_LOOP_POLES_RAD_S,
        PD_CROSSOVER_RAD_S,
        PD_PHASE_MARGIN_DEG,
        PREFILTER_HZ,
        PROPORTIONAL_DAMPING,
        PROPORTIONAL_POLE_RAD_S,
    )

    document = loop_document(params)
    p, pd = document["proportional"], document["pd"]
    per_inch = LBF_N / INCH_M

    def rad_s(value: float) -> str:
        return f"{value:.1f} rad/s"

    checks = [
        near(
            "Appendix 6.1: position gain Kps = Kol·Klv",
            thesis_value=APPENDIX_6_1_POSITION_GAIN_N_M,
            model_value=cable_position_gain(params),
            rel=APPENDIX_6_1_GAIN_TOLERANCE,
            fmt=lambda v: f"{v / per_inch:.0f} lbf/in",
            test=_CH6 + "test_appendix_6_1_gains",
        ),
        near(
            "Appendix 6.1: PD rate gain Kol·Kfv",
            thesis_value=APPENDIX_6_1_RATE_GAIN_N_S_M,
            model_value=cable_rate_gain(params),
            rel=APPENDIX_6_1_GAIN_TOLERANCE,
            fmt=lambda v: f"{v / per_inch:.1f} lbf/(in/s)",
            test=_CH6 + "test_appendix_6_1_gains",
        ),
        near(
            "Fig 6.3: proportional loop (gain 1000), natural frequency of its poles",
            thesis_value=PROPORTIONAL_POLE_RAD_S,
            model_value=min(math.hypot(re, im) for re, im in p["poles"]),
            rel=LOOP_TOLERANCE,
            fmt=rad_s,
            thesis_text='"wild underdamped poles at a 188 rad/sec"',
            test=_CH6 + "test_proportional_loop_poles_near_188_rad_s",
        ),
        near(
            "Fig 6.3: proportional loop, damping ratio",
            thesis_value=PROPORTIONAL_DAMPING,
            model_value=p["damping"],
            rel=LOOP_TOLERANCE,
            fmt=lambda v: f"{v:.4f}",
            thesis_text='"with a damping ratio of .04"',
            test=_CH6 + "test_proportional_loop_damping_ratio_0_04",
            reason="Appendix 6.1's Meq = .094 lbf s²/in and Beq = .13 lbf s/in give "
            "Beq/(2·√(Kps·Meq)) = 0.0037, ten times less than the printed .04",
        ),
        near(
            "Fig 6.5: PD loop crossover",
            thesis_value=PD_CROSSOVER_RAD_S,
            model_value=pd["crossover_rad_s"],
            rel=LOOP_TOLERANCE,
            fmt=rad_s,
            thesis_text='"crossover frequency and bandwidth of about 44 rad/s (7 hz)"',
            test=_CH6 + "test_pd_loop_crossover_and_phase_margin",
        ),
        near(
            "Fig 6.5: PD loop phase margin",
            thesis_value=PD_PHASE_MARGIN_DEG,
            model_value=pd["phase_margin_deg"],
            rel=LOOP_TOLERANCE,
            fmt=lambda v: f"{v:.1f}°",
            thesis_text='"overdamped with 90 degrees phase margin"',
            test=_CH6 + "test_pd_loop_crossover_and_phase_margin",
        ),
    ]
    poles = pd["closed_loop_poles"]
    real = all(im == 0.0 for _, im in poles)
    for k, (name, thesis_value) in enumerate(
        zip(("slow", "fast"), PD_CLOSED_LOOP_POLES_RAD_S, strict=True)
    ):
        check = near(
            f"Fig 6.6: PD closed loop, {name} real pole",
            thesis_value=thesis_value,
            model_value=-poles[k][0] if k < len(poles) else math.nan,
            rel=LOOP_TOLERANCE,
            fmt=rad_s,
            thesis_text=f'"two real poles at 44 r/s and 790 r/s": {thesis_value:g} rad/s',
            test=_CH6 + "test_pd_loop_closed_loop_real_poles",
        )
        if not real:
            check = dataclasses.replace(check, matched=False, miss="the poles are complex")
        checks.append(check)
    checks.append(
        near(
            "Ch 6: prefilter corner",
            thesis_value=2.0 * math.pi * PREFILTER_HZ,
            model_value=params.control.prefilter_rad_s,
            rel=0.02,
            fmt=rad_s,
            thesis_text='"a single pole filter at 6.2 r/s (1hz)"',
            test=_CH6 + "test_prefilter_corner_is_one_hertz",
        )
    )
    figure = save_figure(out_dir, "loops.png", lambda path: plot_loops(params, path))
    return Section(
        title="Cable-length loop",
        thesis_ref="ch 6, figs 6.3, 6.5, 6.6; Appendix 6.1",
        checks=checks,
        figures=[figure],
    )


# --- ch 9: parallel modes and shapes --------------------------------------------------------------


def modes_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 9 parallel modes and shapes (Tables 9.2 and 9.1, fig 9.4)."""
    from server.plots import plot_mode_shapes
    from sim.calibration import (
        MODE1_AXIAL_SHARE_MAX,
        MODE1_ENDPOINT_SHARE,
        NODE_SHARE_MAX,
        TABLE_9_1_HZ,
        TABLE_9_1_TOLERANCE,
        TABLE_9_2_HZ,
        TABLE_9_2_TOLERANCE,
    )

    lengths_in = sorted(TABLE_9_2_HZ)
    documents = modes_document(params, [inch(r) for r in lengths_in])
    by_length = dict(zip(lengths_in, documents, strict=True))

    def hz(value: float) -> str:
        return f"{value:.2f} Hz"

    checks: list[Check] = []
    measured_why = (
        "the model is fitted to the thesis' analytic Table 9.2, which is itself 27% and 40% "
        "below the measured modes at 60 in: the thesis claims the correlation for the longer "
        "spines"
    )
    for length_in in lengths_in:
        for k in (0, 1):
            checks.append(
                near(
                    f"Table 9.2: mode {k + 1} at {length_in:g} in",
                    thesis_value=TABLE_9_2_HZ[length_in][k],
                    model_value=by_length[length_in]["parallel_hz"][k],
                    rel=TABLE_9_2_TOLERANCE,
                    fmt=hz,
                    test=_CH9 + "test_modes_match_table_9_2",
                )
            )
    for length_in in lengths_in:
        if length_in not in TABLE_9_1_HZ:
            continue
        test = "test_modes_correlate_with_table_9_1" + ("_at_60_in" if length_in == 60.0 else "")
        for k in (0, 1):
            checks.append(
                near(
                    f"Table 9.1 (measured): mode {k + 1} at {length_in:g} in",
                    thesis_value=TABLE_9_1_HZ[length_in][k],
                    model_value=by_length[length_in]["parallel_hz"][k],
                    rel=TABLE_9_1_TOLERANCE,
                    fmt=hz,
                    test=_CH9 + test,
                    reason=measured_why,
                )
            )
    for k in (0, 1):
        freqs = [by_length[r]["parallel_hz"][k] for r in lengths_in]
        falling = all(a > b for a, b in itertools.pairwise(freqs))
        checks.append(
            Check(
                statement=f"Tables 9.1/9.2: mode {k + 1} falls as the spine lengthens",
                thesis=" > ".join(hz(TABLE_9_2_HZ[r][k]) for r in lengths_in) + " (Table 9.2)",
                model=" > ".join(hz(f) for f in freqs)
                if falling
                else ", ".join(hz(f) for f in freqs),
                tolerance="strictly falling",
                matched=falling,
                miss=None if falling else "not falling with length",
                test=_CH9 + "test_mode_frequencies_fall_with_spine_length",
            )
        )
    for length_in in lengths_in:
        shape = by_length[length_in]["parallel_shapes"][0]
        share = shape["theta1e"] / shape["theta1"]
        bound = MODE1_ENDPOINT_SHARE * 1.01 if length_in == 70.0 else NODE_SHARE_MAX
        ok = 0.0 < share < NODE_SHARE_MAX and share <= bound
        axial_ok = abs(shape["R"]) < MODE1_AXIAL_SHARE_MAX
        checks.append(
            Check(
                statement=f"Fig 9.4: mode 1 at {length_in:g} in, the endpoint near a node and the "
                "spine bowing outward (θ1e/θ1 between 0 and the bound); the spine's length "
                "hardly moves",
                thesis='"In the lowest modes there are nodes at the endpoint and the pivot"; '
                '"the midpoint of the spine bends outward in relation to the endpoint"',
                model=f"θ1e/θ1 = {share:.3f}, |R| = {abs(shape['R']):.4f}",
                tolerance=f"0 < θ1e/θ1 < {bound:.3g}; |R| < {MODE1_AXIAL_SHARE_MAX:g}",
                matched=ok and axial_ok,
                miss=None
                if ok and axial_ok
                else f"θ1e/θ1 = {share:.3f}, |R| = {abs(shape['R']):.4f}",
                test=_CH9 + "test_mode_1_shape_endpoint_near_a_node_spine_bows_outward",
            )
        )
    if 70.0 in by_length:
        shape = by_length[70.0]["parallel_shapes"][1]
        ok = math.isclose(abs(shape["theta1e"]), 1.0, rel_tol=1e-6) and (
            shape["theta1"] * shape["theta1e"] < 0.0
        )
        checks.append(
            Check(
                statement="Fig 9.4: mode 2 at 70 in, the endpoint moves most, the base the other "
                "way",
                thesis="fig 9.4 (mode 2)",
                model=f"θ1e = {shape['theta1e']:+.3f}, θ1 = {shape['theta1']:+.3f} (largest "
                "component 1)",
                tolerance="|θ1e| is the largest; θ1 of the opposite sign",
                matched=ok,
                miss=None if ok else "another shape",
                test=_CH9 + "test_mode_2_shape_endpoint_swings_against_the_base",
            )
        )
    figure = save_figure(
        out_dir,
        "fig9_4.png",
        lambda path: plot_mode_shapes(
            documents, path, title=f"{params.name}: closed-loop modes (fig 9.4)"
        ),
    )
    rows = tuple(
        (
            f"{r:g}",
            " / ".join(f"{f:.1f}" for f in TABLE_9_2_HZ[r]),
            " / ".join(f"{f:.2f}" for f in by_length[r]["parallel_hz"][:2]),
            " / ".join(f"{f:.1f}" for f in TABLE_9_1_HZ[r]) if r in TABLE_9_1_HZ else "—",
            " / ".join(f"{z:.3f}" for z in by_length[r]["parallel_damping"][:2]),
        )
        for r in lengths_in
    )
    return Section(
        title="Parallel modes and shapes",
        thesis_ref="ch 9, eq 9.13, Tables 9.1 and 9.2, fig 9.4",
        checks=checks,
        figures=[figure],
        table=Table(
            caption="Mode 1 / mode 2 at the vertical, unloaded, Hz",
            columns=("R [in]", "Table 9.2", "model", "Table 9.1 (measured)", "damping ratio"),
            rows=rows,
        ),
    )
