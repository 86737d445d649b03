"""The report's sections that run the simulated robot: the ch 7 step responses and the ch 8
power saving of the minimum-force active spine. Each is a ``server.report`` section function
``f(params, out_dir) -> Section``; these take most of the report's run time."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from server.analyses import power_saving_document, step_document
from server.report import Check, Section, Table, at_most, near, percent, save_figure
from sim.params import RobotParams
from sim.units import INCH_M, LBF_N, inch

__all__ = ["power_saving_section", "step_section"]

_CH7 = "tests/reference/test_chapter7_responses.py::"
_CH8 = "tests/reference/test_chapter8_power.py::"


# --- ch 7: step responses on the nonlinear robot --------------------------------------------------


def step_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 7 step responses (figs 7.2–7.7) on the simulated robot."""
    from server.plots import plot_step
    from sim.robot import RobotSettings, SpineMode
    from sim.step_response import (
        ACTIVE_FORCE_DEVIATION_MAX,
        ACTIVE_LIKE_PASSIVE_MAX,
        ENDPOINT_OVERSHOOT_BAND,
        FORCE_OVERSHOOT,
        FORCE_OVERSHOOT_TOLERANCE,
        FORCE_RISE_TIME_S,
        FORCE_STEP_N,
        LOADED_RISE_TIME_60_S,
        NO_OVERSHOOT,
        READ_OFF_PLOT,
        RISE_TIME_60_S,
        SHORTER_SPINE_SHARE_MAX,
        STEP_LOADED_KG,
        StepResponse,
        spine_force_step,
        step_response,
        xe_step_angle_rad,
    )

    @functools.cache
    def step(
        length_in: float, load_kg: float = 0.0, axis: str = "x", spine: SpineMode = "passive"
    ) -> StepResponse:
        settings = RobotSettings(load_kg=load_kg, spine_mode=spine).validated(params)
        return step_response(
            params,
            axis="x" if axis == "x" else "z",
            spine_length_m=inch(length_in),
            settings=settings,
        )

    loaded = STEP_LOADED_KG
    low, high = ENDPOINT_OVERSHOOT_BAND

    def seconds(value: float) -> str:
        return f"{value:.3f} s"

    def in_band(statement: str, response: StepResponse, test: str, reason: str | None) -> Check:
        value = response.endpoint_magnitude
        ok = low <= value <= high
        return Check(
            statement=statement,
            thesis='"These overshoots are in the 20% to 35% range at 70 inch spine lengths"',
            model=f"endpoint {percent(value)} (base {percent(response.base_magnitude)})",
            tolerance=f"{percent(low)} to {percent(high)}",
            matched=ok,
            miss=None
            if ok
            else f"{100.0 * abs(value - (low if value < low else high)):.1f} points "
            f"{'under' if value < low else 'over'} the band",
            reason=reason,
            test=_CH7 + test,
        )

    checks: list[Check] = []
    for length_in in (50.0, 70.0):
        response = step(length_in)
        checks.append(
            near(
                f"Unloaded Xe step at {length_in:g} in: cable 60% rise time",
                thesis_value=RISE_TIME_60_S,
                model_value=response.rise_time_60_s,
                rel=READ_OFF_PLOT,
                fmt=seconds,
                thesis_text='"60% rise times in the .13 sec range"',
                test=_CH7 + "test_unloaded_cable_step_no_overshoot_and_60_percent_rise_013_s",
            )
        )
        checks.append(
            at_most(
                f"Unloaded Xe step at {length_in:g} in: cable overshoot",
                thesis='"The unloaded cable controls have no overshoot"',
                model_value=response.cable_overshoot,
                limit=NO_OVERSHOOT,
                fmt=percent,
                tolerance=f"< {percent(NO_OVERSHOOT)}",
                test=_CH7 + "test_unloaded_cable_step_no_overshoot_and_60_percent_rise_013_s",
            )
        )
    loaded_70 = step(70.0, loaded)
    checks.append(
        in_band(
            f"Xe step at 70 in with {loaded:.3f} kg (2 lbm): endpoint overshoot",
            loaded_70,
            "test_loaded_70_in_endpoint_overshoot_in_the_20_to_35_percent_band",
            None,
        )
    )
    checks.append(
        at_most(
            "Xe step at 70 in, 2 lbm: the cable itself does not overshoot",
            thesis='"even though the cables are being controlled without overshoot" (ch 9)',
            model_value=loaded_70.cable_overshoot,
            limit=NO_OVERSHOOT,
            fmt=percent,
            tolerance=f"< {percent(NO_OVERSHOOT)}",
            test=_CH7 + "test_loaded_70_in_endpoint_overshoot_in_the_20_to_35_percent_band",
        )
    )
    checks.append(
        in_band(
            "Unloaded Xe step at 70 in: endpoint overshoot",
            step(70.0),
            "test_unloaded_70_in_endpoint_overshoot_in_the_band",
            "unloaded, the calibrated model puts the 70 in endpoint near a node of mode 1 "
            "(fig 9.4), so its first overshoot is small while the base swings",
        )
    )
    short, long = step(50.0, loaded).endpoint_magnitude, loaded_70.endpoint_magnitude
    shorter_ok = short < SHORTER_SPINE_SHARE_MAX * long
    checks.append(
        Check(
            statement="2 lbm: endpoint overshoot at 50 in against 70 in",
            thesis='"much smaller for the shorter spine lengths"',
            model=f"{percent(short)} against {percent(long)}",
            tolerance=f"under {SHORTER_SPINE_SHARE_MAX:g}× the 70 in overshoot",
            matched=shorter_ok,
            miss=None if shorter_ok else f"{short / long:.2f}× the 70 in overshoot",
            test=_CH7 + "test_shorter_spines_overshoot_much_less",
        )
    )
    for length_in, load_kg in ((50.0, 0.0), (70.0, 0.0), (70.0, loaded)):
        response = step(length_in, load_kg)
        ok = response.endpoint_magnitude < response.base_magnitude
        checks.append(
            Check(
                statement=f"Xe step at {length_in:g} in, {'2 lbm' if load_kg else 'unloaded'}: "
                "the endpoint oscillates less than the base",
                thesis='"θe is always less than θ1 for the parallel case" (ch 10)',
                model=f"endpoint {percent(response.endpoint_magnitude)}, base "
                f"{percent(response.base_magnitude)}",
                tolerance="endpoint < base",
                matched=ok,
                miss=None if ok else "the endpoint swings more",
                test=_CH7 + "test_parallel_endpoint_oscillates_less_than_the_base",
            )
        )
    rise = loaded_70.rise_time_60_s
    rise_ok = abs(rise / LOADED_RISE_TIME_60_S - 1.0) <= READ_OFF_PLOT
    slow_ok = loaded_70.current_limited and rise_ok
    peak_a = float(np.max(np.abs(loaded_70.motor_current_a)))
    checks.append(
        Check(
            statement="Xe step at 70 in, 2 lbm: slower, current-limited rise",
            thesis='"The 70 inch loaded spine shows a slower .2 sec. rise time ... attributed '
            'to current limiting in the servo amplifier"',
            model=f"rise {seconds(rise)} (unloaded {seconds(step(70.0).rise_time_60_s)}); "
            f"{'current limited' if loaded_70.current_limited else 'never current limited'}, "
            f"peak {peak_a:.2f} A",
            tolerance="current limited, and 0.2 s ±25%",
            matched=slow_ok,
            miss=None
            if slow_ok
            else "; ".join(
                ([] if loaded_70.current_limited else ["not current limited"])
                + [f"rise {100.0 * (rise / LOADED_RISE_TIME_60_S - 1.0):+.0f}% of 0.2 s"]
            ),
            reason="with the amplifier's ratings (10 A peak, 3 A continuous) the loaded step "
            "stays far below the current limit, so nothing slows it",
            test=_CH7 + "test_loaded_70_in_step_is_slower_and_current_limited",
        )
    )
    force = spine_force_step(params, spine_length_m=inch(70.0))
    force_test = _CH7 + "test_active_spine_15_lbf_force_step"
    checks.append(
        near(
            f"Fig 7.6: active spine force step {FORCE_STEP_N[0] / LBF_N:g} → "
            f"{FORCE_STEP_N[1] / LBF_N:g} lbf, 0–100% rise time",
            thesis_value=FORCE_RISE_TIME_S,
            model_value=force.rise_time_s,
            rel=READ_OFF_PLOT,
            fmt=seconds,
            thesis_text='"a 0 to 100 % rise time in the .02 sec range"',
            test=force_test,
        )
    )
    overshoot_ok = abs(force.overshoot - FORCE_OVERSHOOT) <= FORCE_OVERSHOOT_TOLERANCE
    checks.append(
        Check(
            statement="Fig 7.6: active spine force step, overshoot",
            thesis='"with a 5% overshoot"',
            model=percent(force.overshoot),
            tolerance=f"5% ± {100.0 * FORCE_OVERSHOOT_TOLERANCE:g} points (half a plot grid)",
            matched=overshoot_ok,
            miss=None
            if overshoot_ok
            else f"{100.0 * (force.overshoot - FORCE_OVERSHOOT):+.1f} points",
            test=force_test,
        )
    )
    settled_ok = abs(force.final_progress - 1.0) <= 0.005
    checks.append(
        Check(
            statement="Fig 7.6: the force settles on its new reference",
            thesis="fig 7.6",
            model=f"{percent(force.final_progress)} of the step after {force.t_s[-1]:.2f} s",
            tolerance="within 0.5% of the step",
            matched=settled_ok,
            miss=None if settled_ok else f"{percent(force.final_progress - 1.0)} off",
            test=force_test,
        )
    )
    active_z = step(70.0, 0.0, "z", "active")
    ze_test = _CH7 + "test_active_spine_holds_25_lbf_within_16_percent_during_a_ze_step"
    checks.append(
        at_most(
            "Figs 7.4/7.5: active spine, Ze step at 70 in: spine force departure",
            thesis='"within ±4 lbf or 16% during the transient"',
            model_value=active_z.spine_force_deviation,
            limit=ACTIVE_FORCE_DEVIATION_MAX,
            fmt=percent,
            tolerance=f"≤ {percent(ACTIVE_FORCE_DEVIATION_MAX)}",
            strict=False,
            test=ze_test,
        )
    )
    checks.append(
        at_most(
            "Figs 7.4/7.5: active spine, Ze step: cable overshoot",
            thesis='"There is no overshooting in either case"',
            model_value=active_z.cable_overshoot,
            limit=NO_OVERSHOOT,
            fmt=percent,
            tolerance=f"< {percent(NO_OVERSHOOT)}",
            test=ze_test,
        )
    )
    passive_x, active_x = step(70.0), step(70.0, 0.0, "x", "active")
    angle_step = xe_step_angle_rad(inch(70.0), params.geometry.base_radius_m)
    difference = float(np.max(np.abs(passive_x.theta1e_rad - active_x.theta1e_rad))) / angle_step
    like_test = _CH7 + "test_active_spine_with_constant_reference_responds_like_the_passive"
    checks.append(
        at_most(
            "Ch 7 / conclusion 5: Xe step at 70 in, active spine with a constant reference "
            "against the passive: largest endpoint-angle difference",
            thesis='"The cable position loop and endpoint behavior are identical to the passive '
            'spine transients"',
            model_value=difference,
            limit=ACTIVE_LIKE_PASSIVE_MAX,
            fmt=lambda v: f"{percent(v)} of the step",
            tolerance=f"< {percent(ACTIVE_LIKE_PASSIVE_MAX)} of the step",
            test=like_test,
        )
    )
    checks.append(
        at_most(
            "Fig 7.7: active spine, Xe step: spine force disturbance",
            thesis='"a short spine force disturbance of 2 lbf during the transient"',
            model_value=active_x.spine_force_deviation,
            limit=ACTIVE_LIKE_PASSIVE_MAX,
            fmt=percent,
            tolerance=f"< {percent(ACTIVE_LIKE_PASSIVE_MAX)}",
            test=like_test,
        )
    )
    figures = []
    for name, response, title in (
        ("fig7_2_unloaded_70in.png", step(70.0), "Xe step, 70 in, unloaded"),
        ("fig7_3_loaded_70in.png", loaded_70, "Xe step, 70 in, 2 lbm"),
        ("fig7_4_active_ze_70in.png", active_z, "Ze step, 70 in, active spine"),
    ):
        figures.append(
            save_figure(
                out_dir,
                name,
                functools.partial(plot_step, response, title=f"{params.name}: {title}"),
            )
        )
    documents = [
        step_document(r, load_kg=load, spine=spine)
        for r, load, spine in (
            (step(50.0), 0.0, "passive"),
            (step(70.0), 0.0, "passive"),
            (step(50.0, loaded), loaded, "passive"),
            (loaded_70, loaded, "passive"),
            (active_x, 0.0, "active"),
            (active_z, 0.0, "active"),
        )
    ]
    rows = tuple(
        (
            d["axis"],
            f"{d['spine_length_m'] / INCH_M:.0f}",
            f"{d['load_kg']:.3f}",
            d["spine"],
            "never"
            if d["metrics"]["rise_time_60_s"] is None
            else seconds(d["metrics"]["rise_time_60_s"]),
            percent(d["metrics"]["cable_overshoot"]),
            percent(d["metrics"]["endpoint_magnitude"]),
            percent(d["metrics"]["base_magnitude"]),
            percent(d["metrics"]["spine_force_deviation"]),
        )
        for d in documents
    )
    return Section(
        title="Step responses",
        thesis_ref="ch 7 “Step Response” and “Active Spine”, figs 7.2–7.7; ch 10",
        checks=checks,
        figures=figures,
        table=Table(
            caption="The 1 in cable steps run (each once, reused by every check above)",
            columns=(
                "axis",
                "R [in]",
                "load [kg]",
                "spine",
                "60% rise",
                "cable overshoot",
                "endpoint",
                "base",
                "spine force departure",
            ),
            rows=rows,
        ),
        notes=[
            "Each step runs the full nonlinear simulated robot (drives, limits, friction, "
            "flexible spine) for 2 s after 0.5 s at rest; the force step for 0.3 s."
        ],
    )


# --- ch 8: what the minimum-force active spine saves ---------------------------------------------


def power_saving_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 8 power saving of the minimum-force active spine (conclusions 5 and 6)."""
    from sim.power import (
        DESIGN_LOAD_POWER_TOLERANCE,
        DESIGN_LOAD_POWER_W,
        DESIGN_LOAD_TRAJECTORY,
        POWER_SAVING_CASES,
        TRACKING_ERROR_RATIO_MAX,
        PowerSaving,
        power_saving,
    )
    from sim.trajectories import chapter7_trajectories

    paths = {t.name: t for t in chapter7_trajectories()}
    results: dict[tuple[str, float], PowerSaving] = {
        (name, load): power_saving(params, [paths[name]], load_kg=load)[0]
        for name, load in POWER_SAVING_CASES
    }
    design = results[DESIGN_LOAD_TRAJECTORY]
    checks = [
        near(
            f"Passive spine, {DESIGN_LOAD_TRAJECTORY[0]} with the 1 lbm load: the cable drives' "
            "mean winding loss",
            thesis_value=DESIGN_LOAD_POWER_W,
            model_value=design.passive.motor_w,
            rel=DESIGN_LOAD_POWER_TOLERANCE,
            fmt=lambda v: f"{v:.1f} W",
            thesis_text='"to move the 1 lbm design load around the test robot cable drives use '
            'about 16 watts"',
            test=_CH8 + "test_moving_the_design_load_takes_about_16_watts",
        )
    ]
    for (name, load), result in results.items():
        passive, active = result.passive, result.active_minimum
        ratio = active.tracking_error_rms_m / passive.tracking_error_rms_m
        parts = {
            "costs less in total": active.total_w < passive.total_w,
            "its spine motors draw power": active.spine_w > 0.0,
            "the passive spine draws none": passive.spine_w == 0.0,
            "pushes with less force": active.mean_spine_force_n < passive.mean_spine_force_n,
            "tracks as well": ratio < TRACKING_ERROR_RATIO_MAX,
        }
        ok = all(parts.values())
        checks.append(
            Check(
                statement=f"{name}, {'unloaded' if load == 0.0 else f'{load:.3f} kg'}: the "
                "minimum-force active spine costs less power than the 25 lbf passive spine, "
                "its own motors included, and tracks as well",
                thesis='conclusion 6: "if the spine force is actively controlled to an optimal '
                'minimum ..." the power approaches that of a link manipulator; conclusion 5: '
                "equal performance",
                model=f"saves {percent(result.saving)} ({passive.total_w:.1f} → "
                f"{active.total_w:.1f} W, spine {active.spine_w:.1f} W); RMS error {ratio:.2f}× "
                "the passive's",
                tolerance=f"less total power; RMS error < {TRACKING_ERROR_RATIO_MAX:g}× the "
                "passive's",
                matched=ok,
                miss=None if ok else "not: " + ", ".join(k for k, v in parts.items() if not v),
                test=_CH8 + "test_minimum_force_active_spine_saves_power_and_still_tracks",
            )
        )
    unloaded_doc = power_saving_document(
        [r for (_, load), r in results.items() if load == 0.0], load_kg=0.0
    )
    loaded_results = [r for (_, load), r in results.items() if load > 0.0]
    documents = [unloaded_doc]
    if loaded_results:
        documents.append(power_saving_document(loaded_results, load_kg=loaded_results[0].load_kg))
    rows = tuple(
        (
            t["name"],
            f"{doc['load_kg']:.3f}",
            f"{t['duration_s']:.0f}",
            f"{t['passive']['total_w']:.2f}",
            f"{t['active_minimum']['total_w']:.2f}",
            f"{t['active_minimum']['spine_w']:.2f}",
            percent(t["saving"]),
            f"{1000.0 * t['passive']['tracking_error_rms_m']:.1f} / "
            f"{1000.0 * t['active_minimum']['tracking_error_rms_m']:.1f}",
        )
        for doc in documents
        for t in doc["trajectories"]
    )
    skipped = sorted(set(paths) - {name for name, _ in POWER_SAVING_CASES})
    return Section(
        title="Power: the minimum-force active spine",
        thesis_ref="ch 8 “General”, eqs 8.2–8.4; conclusions 5 and 6",
        checks=checks,
        table=Table(
            caption="Mean winding loss of all drives (eqs 8.2–8.4) on each trajectory, W",
            columns=(
                "trajectory",
                "load [kg]",
                "duration [s]",
                "passive",
                "active minimum",
                "of which spine",
                "saving",
                "RMS error passive / active [mm]",
            ),
            rows=rows,
        ),
        notes=[
            "Runs the subset of the chapter 7 trajectories the reference tests use (the "
            "unloaded circle, the loaded slow and fast boxes), each twice (passive, active); "
            f"left out to keep the report short: {', '.join(skipped)} — "
            "`spar analyze power-saving` runs them all."
        ],
    )
