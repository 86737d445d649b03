"""The report's sections on chapter 8's principal-transform analyses: power effectiveness (eqs
8.5–8.12, fig 8.1) and relative endpoint compliance (eqs 8.14–8.17, figs 8.2–8.3), over the
figures' workspace (20–80 in × 0–60°, base angle 0, zero gravity). Each is a ``server.report``
section function ``f(params, out_dir) -> Section``.

The thesis states these results in words; each check reads a word the way the reference test it
names does (a spread, a slope, a fit), and says so in its tolerance."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np

from server.analyses import compliance_document, power_document
from server.report import Check, Section, holds, save_figure
from sim.fits import at_or_above, line_r_squared, log_log_slope
from sim.params import RobotParams
from sim.units import INCH_M, inch

__all__ = ["compliance_section", "power_effectiveness_section"]

_EFF = "tests/reference/test_chapter8_effectiveness.py::"
_COMP = "tests/reference/test_chapter8_compliance.py::"
_TANGENTIAL = ("+beta", "-beta", "+alpha", "-alpha")
_LINEAR_FIT = 0.99
"""r² a straight-line fit must reach for a dependence to be called linear (as the tests)."""
_READ_OFF_PLOT = 0.25


def power_effectiveness_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 8 power effectiveness (fig 8.1, eqs 8.5–8.12)."""
    from server.plots import plot_power_effectiveness
    from sim.effectiveness import (
        FIGURE_8_ANGLES_RAD,
        FIGURE_8_LENGTHS_M,
        LONG_SPINE_POWER_RATIO,
        RADIAL_EIGENVALUE_LIMIT,
        THREE_MOTOR_SPINE_RATIO,
    )

    _, grid = power_document(
        params, spine_length_m=FIGURE_8_LENGTHS_M, spine_angle_rad=FIGURE_8_ANGLES_RAD
    )
    _, three = power_document(
        params,
        spine_length_m=FIGURE_8_LENGTHS_M,
        spine_angle_rad=FIGURE_8_ANGLES_RAD,
        spine_constant_ratio=THREE_MOTOR_SPINE_RATIO,
    )
    lengths = grid.spine_length_m
    link, cable = grid.link, grid.cable
    checks: list[Check] = []

    radial = link["+radial"]
    spread = float(radial.max() / radial.min())
    tangential_spread = min(
        float(case[key].max() / case[key].min()) for case in (link, cable) for key in _TANGENTIAL
    )
    ok = bool(np.all(np.diff(radial, axis=0) > 0.0)) and spread < 1.2 and tangential_spread > 3.0
    checks.append(
        holds(
            "Fig 8.1: the radial effectiveness is nearly constant, a little lower for short spines",
            thesis='"The effectiveness in the radial direction is approximately constant over '
            'the workspace, decreasing slightly for short spine lengths"',
            model=f"{radial.min():.3f} at 20 in to {radial.max():.3f} at 80 in (max/min "
            f"{spread:.2f}); every tangential spread ≥ {tangential_spread:.1f}",
            tolerance="rising with length; max/min < 1.2 while every tangential one is > 3",
            ok=ok,
            miss=f"max/min {spread:.2f}",
            test=_EFF + "test_radial_effectiveness_is_nearly_constant_and_lower_for_short_spines",
        )
    )
    long = at_or_above(lengths, inch(40.0))
    slopes = [
        log_log_slope(lengths[long], case[key][long, j])
        for case in (link, cable)
        for key in _TANGENTIAL
        for j in range(len(grid.spine_angle_rad))
    ]
    falling = all(
        bool(np.all(np.diff(case[key], axis=0) < 0.0))
        for case in (link, cable)
        for key in _TANGENTIAL
    )
    ok = falling and all(abs(s + 1.0) <= 0.25 for s in slopes)
    checks.append(
        holds(
            "Fig 8.1 / eq 8.10: the tangential effectiveness falls with spine length, as 1/length",
            thesis='"The effectiveness in the iβ tangential direction decreases with increasing '
            'spine length"; eq 8.10: "inversely proportional to the spine length"',
            model=f"falls at every step; log-log slope over 40–80 in {min(slopes):.2f} to "
            f"{max(slopes):.2f}",
            tolerance="strictly falling; slope −1 ± 0.25",
            ok=ok,
            miss=f"slopes {min(slopes):.2f} to {max(slopes):.2f}",
            test=_EFF + "test_tangential_effectiveness_falls_with_spine_length_as_1_over_length",
        )
    )
    beta = link["+beta"]
    from20 = at_or_above(grid.spine_angle_rad, math.radians(20.0))
    from30 = at_or_above(lengths, inch(30.0))
    ok = (
        bool(np.all(beta[:, -1] < beta[:, 0]))
        and bool(np.all(np.diff(beta[:, from20], axis=1) < 0.0))
        and bool(np.all(beta.max(axis=1) / beta[:, 0] < 1.05))
        and bool(np.all(np.diff(cable["-beta"], axis=1) < 0.0))
        and bool(np.all(cable["+beta"][from30, -1] < cable["+beta"][from30, 0]))
    )
    drop = 1.0 - beta[:, -1] / beta[:, 0]
    checks.append(
        holds(
            "Fig 8.1: the iβ effectiveness falls with spine angle over 0–60°",
            thesis='"The effectiveness in the iβ tangential direction decreases with '
            'increasing ... spine angle"',
            model=f"link: {100 * drop.min():.0f}–{100 * drop.max():.0f}% lower at 60° than at 0°",
            tolerance="lower at 60° (link, cable −iβ; cable +iβ from 30 in); monotonic from 20°",
            ok=ok,
            miss="rises somewhere",
            test=_EFF + "test_beta_effectiveness_falls_with_spine_angle",
        )
    )
    strict = all(
        bool(np.all(np.diff(case[key], axis=1) < 0.0))
        for case in (link, cable)
        for key in ("+beta", "-beta")
    )
    rise = float(beta.max(axis=1)[0] / beta[0, 0] - 1.0)
    checks.append(
        holds(
            "Fig 8.1, read strictly: the iβ effectiveness falls at every step of spine angle",
            thesis='"decreases with increasing ... spine angle"',
            model=f"near the vertical it first rises (link at 20 in: +{100 * rise:.1f}%)"
            if not strict
            else "falls at every step",
            tolerance="strictly falling at every length, both cases",
            ok=strict,
            miss="rises near the vertical",
            reason="near the vertical the model's iβ effectiveness first rises a little before "
            "it falls",
            test=_EFF + "test_beta_effectiveness_falls_at_every_step_of_spine_angle",
        )
    )
    changes = [
        float(np.max(np.abs(case[key][:, -1] / case[key][:, 0] - 1.0)))
        for case in (link, cable)
        for key in ("+alpha", "-alpha")
    ]
    alpha_change = 1.0 - link["+alpha"][:, -1] / link["+alpha"][:, 0]
    ok = max(changes) < _READ_OFF_PLOT and bool(np.all(alpha_change[from30] < 0.5 * drop[from30]))
    checks.append(
        holds(
            "Ch 8: the iα effectiveness is hardly affected by spine angle",
            thesis='"In the iα direction ... the effectiveness also decreases with increasing '
            'spine length but is unaffected by spine angle"',
            model=f"changes by at most {100 * max(changes):.0f}% over 0–60°",
            tolerance="under ±25% (read off a plot); under half iβ's change from 30 in",
            ok=ok,
            miss=f"{100 * max(changes):.0f}%",
            test=_EFF + "test_alpha_effectiveness_is_hardly_affected_by_spine_angle",
        )
    )
    same_retracting = bool(np.allclose(cable["-radial"], link["-radial"], rtol=1e-9, atol=0.0))
    better_extending = bool(np.all(cable["+radial"] > link["+radial"]))
    worse_tangential = all(bool(np.all(cable[k] < link[k])) for k in _TANGENTIAL)
    ok = same_retracting and better_extending and worse_tangential
    checks.append(
        holds(
            "Fig 8.1: the cable case against the link case",
            thesis='"In the retracting radial direction the two cases are the same while in the '
            'extending radial direction the cable case appears better"; "in the tangential '
            'directions the cable case is always less effective than the link case"',
            model=f"retracting {'equal' if same_retracting else 'different'}; extending cable "
            f"{cable['+radial'].min():.2f} against link ≤ {link['+radial'].max():.2f}; "
            f"tangential {'always less' if worse_tangential else 'not always less'}",
            tolerance="equal to rounding; greater everywhere; less at every grid point",
            ok=ok,
            miss="one of the three does not hold",
            test=_EFF + "test_cable_case_against_link_case",
        )
    )
    for grid_, name, test, reason in (
        (
            grid,
            "eq 8.9's spine (Ks = 3 Kw)",
            "test_eq_8_9_spine_constant_matches_the_radial_link_case",
            "with eq 8.9's Ks = 3 Kw the outward radial cable case is Ks/Km = 3, far above the "
            "link case; eq 8.12's three-motor spine (Ks = √3 Kw) is the one that matches",
        ),
        (
            three,
            "eq 8.12's three-motor spine (Ks = √3 Kw)",
            "test_three_motor_spine_matches_the_radial_link_case",
            None,
        ),
    ):
        value, target = float(grid_.cable["+radial"][-1, 0]), float(grid_.link["+radial"][-1, 0])
        rel = 0.05 if reason else 0.02
        deviation = value / target - 1.0
        checks.append(
            holds(
                f"Ch 8: with {name}, the outward radial effectiveness at 80 in matches the link "
                "case",
                thesis='"The value of Ks was chosen arbitrarily to match effectiveness in the '
                'radial direction at large extensions"',
                model=f"cable {value:.3f} against link {target:.3f}",
                tolerance=f"±{100 * rel:g}%",
                ok=bool(
                    np.allclose(
                        grid_.cable["+radial"][-1], grid_.link["+radial"][-1], rtol=rel, atol=0.0
                    )
                ),
                miss=f"{100 * deviation:+.0f}% (allowed ±{100 * rel:g}%)",
                reason=reason,
                test=_EFF + test,
            )
        )
    ratio = grid.spine_power_ratio[-1]
    eigenvalue = grid.axes.values[-1, :, 0]
    ok = bool(
        np.allclose(ratio, LONG_SPINE_POWER_RATIO, rtol=0.02, atol=0.0)
        and np.allclose(eigenvalue, RADIAL_EIGENVALUE_LIMIT, rtol=0.03, atol=0.0)
        and np.all(np.diff(grid.spine_power_ratio, axis=0) < 0.0)
    )
    checks.append(
        holds(
            "Eq 8.12: with a constant spine force and no load, the total power is twice the "
            "spine's own for long spines",
            thesis='Pt = 2/3·F_s²/Km², "twice that of just the spine alone"; the radial '
            'eigenvalue "approaching 1/3"',
            model=f"Pt·Km²/F_s² = {ratio.max():.3f} at 80 in ({grid.spine_power_ratio.max():.3f} "
            f"at 20 in); LC's radial eigenvalue {eigenvalue.min():.3f}–{eigenvalue.max():.3f}",
            tolerance="2/3 ± 2% and 1/3 ± 3% at 80 in; larger for shorter spines",
            ok=ok,
            miss=f"{ratio.max():.3f}",
            test=_EFF + "test_eq_8_12_constant_spine_force_costs_twice_the_spine_power",
        )
    )
    figure = save_figure(
        out_dir,
        "fig8_1.png",
        functools.partial(
            plot_power_effectiveness, grid, title=f"{params.name}: power effectiveness (fig 8.1)"
        ),
    )
    return Section(
        title="Power effectiveness",
        thesis_ref="ch 8 “Power Results” and “Power Consumption in a Constant Force Passive "
        "Spine”, eqs 8.5–8.12, fig 8.1; conclusions 6 and 7",
        checks=checks,
        figures=[figure],
        notes=[
            f"Grid: spine length {lengths[0] / INCH_M:.0f}–{lengths[-1] / INCH_M:.0f} in every "
            "10 in × spine angle 0–60° every 10°, base angle 0, zero gravity; the cable case "
            "with the minimum-force active spine."
        ],
    )


def compliance_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 8 relative endpoint compliance (figs 8.2–8.3, eqs 8.14–8.17)."""
    from server.plots import plot_compliance
    from sim.effectiveness import FIGURE_8_ANGLES_RAD, FIGURE_8_LENGTHS_M

    _, grid = compliance_document(
        params, spine_length_m=FIGURE_8_LENGTHS_M, spine_angle_rad=FIGURE_8_ANGLES_RAD
    )
    lengths, angles = grid.spine_length_m, grid.spine_angle_rad
    radial, beta, alpha = (grid.directional[k] for k in ("radial", "beta", "alpha"))
    checks: list[Check] = []

    least = min(float((grid.directional[k] / radial).min()) for k in ("beta", "alpha"))
    checks.append(
        holds(
            "Fig 8.2: much stiffer radially than tangentially",
            thesis='"the manipulator is much stiffer in the radial direction than the '
            'tangential direction. The radial stiffness is fairly constant over the workspace"',
            model=f"radial compliance {radial.min():.3f}–{radial.max():.3f}; each tangential one "
            f"≥ {least:.1f}× it",
            tolerance="tangential ≥ 5× radial at every grid point",
            ok=least >= 5.0,
            miss=f"only {least:.1f}×",
            test=_COMP + "test_stiffest_radially_with_a_fairly_constant_radial_compliance",
        )
    )
    fits = [
        max(line_r_squared(lengths, 1.0 / beta[:, j]), line_r_squared(lengths, beta[:, j]))
        for j in range(len(angles))
    ]
    checks.append(
        holds(
            "Fig 8.3: the iβ stiffness falls linearly with spine length",
            thesis='"The tangential stiffness in the iβ direction decreases linearly with '
            'increasing spine length"',
            model=f"a line in R fits the stiffness or the compliance to r² ≥ {min(fits):.3f} "
            "at worst",
            tolerance=f"r² ≥ {_LINEAR_FIT} at every angle",
            ok=min(fits) >= _LINEAR_FIT,
            miss=f"r² = {min(fits):.3f}",
            reason="the model's iβ stiffness goes roughly as 1/R² (the tangential force needs "
            "tensions that grow with the cable length), not linearly",
            test=_COMP + "test_beta_stiffness_falls_linearly_with_spine_length",
        )
    )
    stiffness = 1.0 / beta
    beta2 = angles**2
    from40 = [int(i) for i in np.flatnonzero(at_or_above(lengths, inch(40.0)))]

    def quadratic(i: int) -> bool:
        return (
            line_r_squared(beta2, stiffness[i]) >= _LINEAR_FIT
            and float(np.polyfit(beta2, stiffness[i], 1)[0]) < 0.0
        )

    drops = [1.0 - stiffness[i, -1] / stiffness[i, 0] for i in from40]
    ok = all(quadratic(i) and 0.6 < d < 0.75 for i, d in zip(from40, drops, strict=True))
    checks.append(
        holds(
            "Fig 8.3: the iβ stiffness falls quadratically with spine angle (spines from 40 in)",
            thesis='"... and quadratically with increasing spine angle"',
            model=f"a line in β² fits it to r² ≥ "
            f"{min(line_r_squared(beta2, stiffness[i]) for i in from40):.4f}; "
            f"{100 * min(drops):.0f}–{100 * max(drops):.0f}% lower at 60°",
            tolerance=f"r² ≥ {_LINEAR_FIT}, falling, by 60–75% at 60°",
            ok=ok,
            miss="not a falling parabola",
            test=_COMP + "test_beta_stiffness_falls_quadratically_with_spine_angle",
        )
    )
    every = min(line_r_squared(beta2, stiffness[i]) for i in range(len(lengths)))
    checks.append(
        holds(
            "Fig 8.3, at every spine length of the figure (20–80 in): quadratic in spine angle",
            thesis='"... and quadratically with increasing spine angle"',
            model=f"worst r² = {every:.3f}",
            tolerance=f"r² ≥ {_LINEAR_FIT} at every length",
            ok=every >= _LINEAR_FIT,
            miss=f"r² = {every:.3f}",
            reason="at short spines the iβ stiffness first rises with spine angle before it falls",
            test=_COMP + "test_beta_stiffness_falls_quadratically_with_spine_angle_at_every_length",
        )
    )
    from30 = at_or_above(lengths, inch(30.0))
    from50deg = at_or_above(angles, math.radians(50.0))
    ok = (
        bool(np.allclose(alpha[:, 0], beta[:, 0], rtol=1e-9, atol=0.0))
        and bool(np.all(alpha[:, -1] < beta[:, -1]))
        and bool(np.all(alpha[np.ix_(from30, from50deg)] < beta[np.ix_(from30, from50deg)]))
    )
    checks.append(
        holds(
            "Ch 8: stiffer in iα than in iβ away from the vertical",
            thesis='"The manipulator is stiffer in the iα direction (which is not shown) than in '
            'the iβ direction"',
            model="equal at the vertical; iα the stiffer at 60° at every length and from 50° for "
            "spines from 30 in"
            if ok
            else "not so",
            tolerance="as the model",
            ok=ok,
            miss="iα the more compliant somewhere far from the vertical",
            test=_COMP + "test_alpha_is_stiffer_than_beta_away_from_the_vertical",
        )
    )
    everywhere = bool(np.all(alpha[:, 1:] < beta[:, 1:]))
    worse = int(np.sum(alpha[:, 1:] >= beta[:, 1:]))
    checks.append(
        holds(
            "Ch 8, read strictly: stiffer in iα than in iβ at every pose off the vertical",
            thesis='"stiffer in the iα direction ... than in the iβ direction"',
            model="everywhere" if everywhere else f"iα the more compliant at {worse} grid poses",
            tolerance="every grid pose with β > 0",
            ok=everywhere,
            miss=f"{worse} grid poses",
            reason="iα is the stiffer only beyond a crossover spine angle that falls with spine "
            "length; nearer the vertical it is the more compliant",
            test=_COMP + "test_alpha_is_stiffer_than_beta_everywhere_off_the_vertical",
        )
    )
    alpha_rise = alpha[:, -1] / alpha[:, 0] - 1.0
    beta_rise = beta[:, -1] / beta[:, 0] - 1.0
    from40_mask = at_or_above(lengths, inch(40.0))
    ok = (
        bool(np.all(np.diff(alpha, axis=0) > 0.0))
        and bool(np.all(alpha_rise[from40_mask] < _READ_OFF_PLOT))
        and bool(np.all(alpha_rise[from30] < beta_rise[from30] / 3.0))
    )
    checks.append(
        holds(
            "Ch 8: the iα stiffness falls with spine length and changes little with spine angle "
            "(spines from 40 in)",
            thesis='"The iα stiffness decreases with spine length but is unaffected by spine '
            'angle"',
            model=f"iα compliance rises by {100 * alpha_rise[from40_mask].min():.0f}–"
            f"{100 * alpha_rise[from40_mask].max():.0f}% over 0–60° (iβ: "
            f"{100 * beta_rise[from40_mask].min():.0f}–{100 * beta_rise[from40_mask].max():.0f}%)",
            tolerance="under ±25% (read off a plot) from 40 in; under a third of iβ's rise "
            "from 30 in",
            ok=ok,
            miss="changes more",
            test=_COMP + "test_alpha_compliance_changes_little_with_spine_angle",
        )
    )
    worst = float(np.max(np.abs(alpha_rise)))
    checks.append(
        holds(
            "Ch 8, at every spine length of the figure (20–80 in): iα unaffected by spine angle",
            thesis='"... but is unaffected by spine angle"',
            model=f"iα compliance changes by up to {100 * worst:.0f}% over 0–60°",
            tolerance="under ±25% at every length",
            ok=worst < _READ_OFF_PLOT,
            miss=f"{100 * worst:.0f}%",
            reason="at the shortest spines the iα compliance rises with the angle as much as "
            "the iβ one",
            test=_COMP + "test_alpha_compliance_is_unaffected_by_spine_angle_at_every_length",
        )
    )
    figure = save_figure(
        out_dir,
        "fig8_2_3.png",
        functools.partial(
            plot_compliance, grid, title=f"{params.name}: relative compliance (figs 8.2–8.3)"
        ),
    )
    return Section(
        title="Endpoint compliance",
        thesis_ref="ch 8 “Compliance”, eqs 8.14–8.17, figs 8.2–8.3; conclusion 8",
        checks=checks,
        figures=[figure],
        notes=[
            "Relative compliance in a direction is Ka·deflection/force along it (dᵀ LC d); "
            "relative stiffness is its inverse. Same grid as fig 8.1."
        ],
    )
