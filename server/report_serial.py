"""The report's sections on the equivalent serial robot: its modes (ch 9, Table 9.3, fig 9.5)
and chapter 10's comparison of the two robots on the linear models (figs 10.4–10.11). Each is a
``server.report`` section function ``f(params, out_dir) -> Section``.

The readings of the thesis' words (a factor for "substantially", a tenth for "drastically") are
those of the reference tests named in each check."""

from __future__ import annotations

import functools
import itertools
from pathlib import Path
from typing import Literal

import numpy as np

from server.analyses import chapter10_document, serial_modes_document
from server.report import Check, Section, Table, holds, near, percent, save_figure
from sim.params import RobotParams
from sim.units import INCH_M, inch

__all__ = ["chapter10_section", "serial_modes_section"]

_SERIAL = "tests/reference/test_chapter9_serial.py::"
_CH10 = "tests/reference/test_chapter10_comparison.py::"

_Study = Literal["spine_length_m", "actuator_stiffness_scale", "rod_stiffness_scale"]


def _hz(value: float) -> str:
    return f"{value:.2f} Hz"


def serial_modes_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 9 serial modes and shapes (Table 9.3, fig 9.5)."""
    from server.plots import plot_serial_mode_shapes
    from sim.chapter10 import LOADED_KG
    from sim.serial import TABLE_9_3_HZ, TABLE_9_3_TOLERANCE

    lengths_in = sorted(TABLE_9_3_HZ)
    lengths = [inch(r) for r in lengths_in]
    unloaded = dict(zip(lengths_in, serial_modes_document(params, lengths), strict=True))
    loaded = dict(
        zip(lengths_in, serial_modes_document(params, lengths, load_kg=LOADED_KG), strict=True)
    )
    checks: list[Check] = []
    for length_in, mode in itertools.product(lengths_in, (0, 1)):
        checks.append(
            near(
                f"Table 9.3: serial mode {mode + 1} at {length_in:g} in",
                thesis_value=TABLE_9_3_HZ[length_in][mode],
                model_value=unloaded[length_in]["serial_hz"][mode],
                rel=TABLE_9_3_TOLERANCE,
                fmt=_hz,
                test=_SERIAL + f"test_serial_modes_match_table_9_3[{length_in}-{mode}]",
                reason="a prediction: the serial robot is built from the parameters calibrated "
                "on the parallel robot and never fitted to Table 9.3; its modes rest on the "
                "rod stiffness Kr, which the parallel modes pin down only loosely",
            )
        )
    for mode in (0, 1):
        freqs = [unloaded[r]["serial_hz"][mode] for r in lengths_in]
        falling = all(a > b for a, b in itertools.pairwise(freqs))
        checks.append(
            holds(
                f"Table 9.3: serial mode {mode + 1} falls as the spine lengthens",
                thesis=" > ".join(_hz(TABLE_9_3_HZ[r][mode]) for r in lengths_in),
                model=", ".join(_hz(f) for f in freqs),
                tolerance="strictly falling",
                ok=falling,
                miss="not falling with length",
                test=_SERIAL + "test_serial_frequencies_fall_with_spine_length",
            )
        )
    for length_in in lengths_in:
        shape = unloaded[length_in]["serial_shapes"][0]
        ok = (
            abs(shape["theta1e"] - 1.0) < 1e-6
            and 0.2 < shape["theta1"] < 0.7
            and abs(shape["theta_m"]) < 0.05
        )
        checks.append(
            holds(
                f"Fig 9.5: serial mode 1 at {length_in:g} in moves every mass the same way, "
                "the endpoint most",
                thesis='"the serial case always assumes modes where all masses are moving in '
                'the same direction" (ch 10); fig 9.5: θ1e 1, θ1 .27–.59',
                model=f"θ1e = {shape['theta1e']:.3f}, θ1 = {shape['theta1']:.3f}, "
                f"θm = {shape['theta_m']:.3f}",
                tolerance="θ1e = 1, 0.2 < θ1 < 0.7, |θm| < 0.05",
                ok=ok,
                miss="another shape",
                test=_SERIAL + "test_serial_mode_1_moves_every_mass_the_same_way",
            )
        )
    against = [unloaded[r]["serial_shapes"][1] for r in lengths_in]
    ok = all(s["theta1e"] * s["theta1"] < 0.0 for s in against)
    checks.append(
        holds(
            "Fig 9.5: serial mode 2 swings the endpoint against the base (60, 70, 80 in)",
            thesis="fig 9.5 (mode 2)",
            model=", ".join(f"θ1e/θ1 = {s['theta1e'] / s['theta1']:.2f}" for s in against),
            tolerance="opposite signs at every length",
            ok=ok,
            miss="the same sign somewhere",
            test=_SERIAL + "test_serial_mode_2_swings_endpoint_against_base",
        )
    )
    for length_in in lengths_in:
        u, ld = unloaded[length_in], loaded[length_in]
        higher = u["serial_hz"][0] > u["parallel_hz"][0]
        lower = ld["serial_hz"][0] < 0.8 * ld["parallel_hz"][0]
        checks.append(
            holds(
                f"Mode 1 at {length_in:g} in: the serial robot's is higher unloaded and much "
                "lower loaded (2 lbm) than the parallel robot's",
                thesis='"generally higher than the parallel robot for the unloaded case, but are '
                'substantially lower than the parallel robot for the loaded case"',
                model=f"unloaded {_hz(u['serial_hz'][0])} against {_hz(u['parallel_hz'][0])}; "
                f"loaded {_hz(ld['serial_hz'][0])} against {_hz(ld['parallel_hz'][0])}",
                tolerance="unloaded higher; loaded under 0.8× the parallel's",
                ok=higher and lower,
                miss=("" if higher else "not higher unloaded; ")
                + ("" if lower else "not substantially lower loaded"),
                test=_SERIAL + "test_serial_is_higher_unloaded_and_lower_loaded_than_parallel",
            )
        )
    figure = save_figure(
        out_dir,
        "fig9_5.png",
        functools.partial(
            plot_serial_mode_shapes,
            list(unloaded.values()),
            title=f"{params.name}: the equivalent serial robot's modes (fig 9.5)",
        ),
    )
    rows = tuple(
        (
            f"{r:g}",
            " / ".join(f"{f:.1f}" for f in TABLE_9_3_HZ[r]),
            " / ".join(f"{f:.2f}" for f in unloaded[r]["serial_hz"][:2]),
            " / ".join(f"{f:.2f}" for f in unloaded[r]["parallel_hz"][:2]),
            f"{loaded[r]['serial_hz'][0]:.2f} / {loaded[r]['parallel_hz'][0]:.2f}",
        )
        for r in lengths_in
    )
    return Section(
        title="Serial modes and shapes",
        thesis_ref="ch 9 “Flexible Serial Robot Dynamics”, eq 9.15, Table 9.3, fig 9.5",
        checks=checks,
        figures=[figure],
        table=Table(
            caption="Mode 1 / mode 2 at the vertical, Hz",
            columns=(
                "R [in]",
                "Table 9.3",
                "serial model",
                "parallel model",
                "mode 1 loaded: serial / parallel",
            ),
            rows=rows,
        ),
    )


def chapter10_section(params: RobotParams, out_dir: Path) -> Section:
    """Ch 10 parallel against serial on the linear models (figs 10.4–10.11)."""
    from server.plots import plot_chapter10, plot_frequency_responses
    from sim.chapter10 import (
        LOADED_ENDPOINT_RATIO,
        LOADED_KG,
        MEASUREMENT_STEP_RAD,
        NOMINAL_SPINE_M,
        RESONANCES_ABOVE_RAD_S,
        SERIAL_WINS_ABOVE_KR,
        SHORT_UNLOADED_LENGTH_M,
        STIFFNESS_SCALES,
        Robot,
        angle_step_rad,
        chapter10_sweeps,
        frequency_responses,
        linear_step,
    )

    robots: tuple[Robot, Robot] = ("parallel", "serial")
    cases = [(robot, load) for robot in robots for load in (0.0, LOADED_KG)]
    nominal = [linear_step(params, robot=robot, load_kg=load) for robot, load in cases]
    sweeps = {sweep.parameter: sweep for sweep in chapter10_sweeps(params)}
    frequency = {
        (robot, load > 0.0): frequency_responses(params, robot=robot, load_kg=load)
        for robot, load in cases
    }
    loads = (False, True)

    def load_name(loaded: bool) -> str:
        return "loaded" if loaded else "unloaded"

    checks: list[Check] = []
    step = angle_step_rad(params, NOMINAL_SPINE_M)
    checks.append(
        holds(
            "The 1 in cable step as a spine-angle step, at 70 in",
            thesis='"approximately .056 radians"',
            model=f"{step:.4f} rad",
            tolerance="±0.0005 rad (the last printed digit)",
            ok=abs(step - MEASUREMENT_STEP_RAD) <= 0.0005,
            miss=f"{step - MEASUREMENT_STEP_RAD:+.4f} rad",
            test=_CH10 + "test_the_step_is_056_rad",
        )
    )
    by_length = sweeps["spine_length_m"]
    ratio = np.array(by_length.endpoint_magnitude[("parallel", True)]) / np.array(
        by_length.endpoint_magnitude[("serial", True)]
    )
    low, high = LOADED_ENDPOINT_RATIO
    checks.append(
        holds(
            "Loaded (2 lbm): parallel endpoint magnitude over the serial's, at every spine "
            "length of fig 10.9",
            thesis='"the magnitudes of the oscillations are decreased by 1/2 to 1/3" '
            "(conclusion 9)",
            model=f"{ratio.min():.2f} to {ratio.max():.2f}",
            tolerance="between 1/3 and 1/2",
            ok=bool(np.all(ratio >= low) and np.all(ratio <= high)),
            miss=f"{ratio.min():.2f} to {ratio.max():.2f}",
            test=_CH10 + "test_loaded_parallel_endpoint_is_a_half_to_a_third_of_serial",
        )
    )
    names = {
        "spine_length_m": "spine length",
        "actuator_stiffness_scale": "Ka",
        "rod_stiffness_scale": "Kr",
    }
    for study, sweep in sweeps.items():
        ok = sweep.endpoint_against_base("parallel") and sweep.endpoint_against_base("serial")
        checks.append(
            holds(
                f"The {names[study]} study: θe below θ1 for the parallel robot, above it for "
                "the serial one",
                thesis='"θe is always less than θ1 for the parallel case; while θe is always '
                'greater than θ1 for the serial case"',
                model="holds in every case" if ok else "fails in a case",
                tolerance="every case of the study, both loads (a robot that does not "
                "oscillate at all is left out)",
                ok=ok,
                miss="fails in a case",
                test=_CH10 + "test_endpoint_below_base_for_parallel_above_for_serial",
            )
        )
    falling = all(
        bool(np.all(np.diff(series) >= 0.0))
        for key in by_length.endpoint_magnitude
        for series in (by_length.endpoint_magnitude[key], by_length.base_magnitude[key])
    )
    checks.append(
        holds(
            "Fig 10.9: endpoint and base magnitudes fall as the spine shortens",
            thesis='"For both manipulator types and loads the endpoint and base magnitudes '
            'decrease with decreasing spine length"',
            model="both robots, both loads" if falling else "not everywhere",
            tolerance="never rising from shorter to longer",
            ok=falling,
            miss="a magnitude rises as the spine shortens",
            test=_CH10 + "test_magnitudes_fall_as_the_spine_shortens",
        )
    )
    wins = all(
        p < s
        for loaded in loads
        for length, p, s in zip(
            by_length.values,
            by_length.endpoint_magnitude[("parallel", loaded)],
            by_length.endpoint_magnitude[("serial", loaded)],
            strict=True,
        )
        if loaded or length >= SHORT_UNLOADED_LENGTH_M - 1e-9
    )
    shortest = by_length.values[0]
    short_p = by_length.endpoint_magnitude[("parallel", False)][0]
    short_s = by_length.endpoint_magnitude[("serial", False)][0]
    checks.append(
        holds(
            "Fig 10.9: the parallel endpoint magnitude is below the serial's, but for short "
            "unloaded spines",
            thesis='"for all spine lengths and loadings except for the unloaded case less than '
            '60 inches"',
            model=("below in every other case" if wins else "not below in every other case")
            + f"; unloaded at {shortest / INCH_M:.0f} in: parallel {percent(short_p)}, serial "
            f"{percent(short_s)}",
            tolerance="below in every loaded case and every unloaded one from 60 in; the serial "
            "no worse at the shortest unloaded spine",
            ok=wins and short_s <= short_p,
            miss="the parallel endpoint loses a case, or wins the short unloaded one",
            test=_CH10 + "test_parallel_endpoint_beats_serial_except_short_unloaded",
        )
    )
    for study, sweep in sweeps.items():
        ok = sweep.below_everywhere("serial", "parallel", base=True)
        checks.append(
            holds(
                f"The {names[study]} study: the serial base magnitude is below the parallel's",
                thesis='"The base magnitudes of the serial manipulator are less than those of '
                'the parallel manipulator"',
                model="every case" if ok else "not every case",
                tolerance="every case of the study, both loads",
                ok=ok,
                miss="a case where the serial base swings more",
                test=_CH10 + "test_serial_base_magnitude_is_always_smaller",
            )
        )

    ka = sweeps["actuator_stiffness_scale"]
    lower = all(
        bool(np.all(np.diff(s) < 0.0)) for s in ka.endpoint_magnitude.values()
    ) and ka.below_everywhere("parallel", "serial")
    checks.append(
        holds(
            "Fig 10.10: stiffer actuators lower every endpoint magnitude, the parallel below the "
            "serial",
            thesis='"For increasing actuator stiffness Ka the end magnitudes decrease for both '
            'manipulators and loadings"',
            model="falls at every step, both robots and loads" if lower else "not everywhere",
            tolerance="strictly falling over ½–10 Ka; parallel < serial",
            ok=lower,
            miss="not everywhere",
            test=_CH10 + "test_stiffer_actuators_lower_every_endpoint_magnitude",
        )
    )
    for loaded, test in (
        (
            True,
            "test_stiffer_actuators_help_the_parallel_endpoint_drastically_the_serial_moderately",
        ),
        (False, "test_stiffer_actuators_help_the_unloaded_serial_endpoint_only_moderately"),
    ):
        p, s = (
            sweeps["actuator_stiffness_scale"].stiffening("parallel", loaded),
            sweeps["actuator_stiffness_scale"].stiffening("serial", loaded),
        )
        ok = s > 0.5 and (p < 0.1 or not loaded)
        checks.append(
            holds(
                f"Fig 10.10, {load_name(loaded)}: 10× Ka takes the parallel endpoint magnitude "
                "down drastically, the serial only moderately",
                thesis='"In the parallel case the endpoint magnitude can be decreased '
                "drastically by increasing the actuator stiffness whereas only a moderate "
                'improvement can be gained in the serial case"',
                model=f"parallel to {percent(p)}, serial to {percent(s)} of nominal",
                tolerance="parallel under a tenth, serial above half"
                if loaded
                else "serial above half",
                ok=ok,
                miss=f"serial to {percent(s)}",
                reason=None
                if loaded
                else "unloaded, 10× Ka helps the serial endpoint as drastically as the "
                "parallel one: the thesis' contrast holds loaded only",
                test=_CH10 + test,
            )
        )
    bases = {
        (robot, loaded): sweeps["actuator_stiffness_scale"].stiffening(robot, loaded, base=True)
        for robot in robots
        for loaded in loads
    }
    ok = all(bases[("serial", ld)] < 0.1 and bases[("parallel", ld)] > 0.25 for ld in loads)
    checks.append(
        holds(
            "Fig 10.10: 10× Ka takes the serial base magnitude down drastically, the parallel "
            "only moderately",
            thesis='"increasing actuator stiffness will reduce the serial base magnitude '
            'drastically but only moderately for the parallel case"',
            model=", ".join(f"{r} {load_name(ld)} to {percent(v)}" for (r, ld), v in bases.items()),
            tolerance="serial under a tenth, parallel above a quarter, both loads",
            ok=ok,
            miss="not both",
            test=_CH10 + "test_stiffer_actuators_help_the_serial_base_drastically_the_parallel_"
            "moderately",
        )
    )
    kr = sweeps["rod_stiffness_scale"]
    ok = all(
        bool(np.all(np.diff(kr.endpoint_magnitude[("parallel", ld)]) > 0.0))
        and bool(np.all(np.diff(kr.endpoint_magnitude[("serial", ld)]) < 0.0))
        and bool(np.all(np.diff(kr.base_magnitude[("parallel", ld)]) < 0.0))
        and bool(np.all(np.diff(kr.base_magnitude[("serial", ld)]) > 0.0))
        for ld in loads
    )
    checks.append(
        holds(
            "Fig 10.11: a stiffer rod raises the parallel endpoint magnitude and lowers the "
            "serial's; the bases the other way",
            thesis='"For increasing spine stiffness the endpoint magnitude for the parallel '
            'manipulator increases while the serial decreases, for both loadings"',
            model="monotonic as stated" if ok else "not monotonic as stated",
            tolerance="monotonic over ½–10 Kr, both loads",
            ok=ok,
            miss="a study curve turns",
            test=_CH10 + "test_stiffer_rod_raises_the_parallel_endpoint_and_lowers_the_serial",
        )
    )
    above = [k for k, v in enumerate(STIFFNESS_SCALES) if v > SERIAL_WINS_ABOVE_KR]
    p_end = kr.endpoint_magnitude[("parallel", False)]
    s_end = kr.endpoint_magnitude[("serial", False)]
    ok = all(p_end[k] > s_end[k] for k in above)
    checks.append(
        holds(
            "Fig 10.11, unloaded: above 5 Kr the serial endpoint magnitude is the smaller",
            thesis='"the endpoint magnitudes of the parallel manipulator are smaller except in '
            'the unloaded case for stiffnesses above 5Kr"',
            model=", ".join(
                f"{STIFFNESS_SCALES[k]:g} Kr: parallel {percent(p_end[k])}, serial "
                f"{percent(s_end[k])}"
                for k in above
            ),
            tolerance="serial below parallel above 5 Kr",
            ok=ok,
            miss="the parallel stays below",
            reason="the curves close in but do not cross",
            test=_CH10 + "test_unloaded_serial_endpoint_wins_above_5_kr",
        )
    )

    resonant = {key: fr.open_loop_resonances_rad_s() for key, fr in frequency.items()}
    ok = all(bool(np.any(v > RESONANCES_ABOVE_RAD_S)) for v in resonant.values())
    checks.append(
        holds(
            "Figs 10.4/10.5: open loop, motor current to cable, damped resonant peaks above "
            "10 rad/s (both robots, both loads)",
            thesis='"frequency response from motor current to cable position show damped '
            'resonant peaks above 10 r/s for both the loaded and unloaded cases"',
            model="; ".join(
                f"{r} {load_name(ld)}: "
                + (f"{v[v > RESONANCES_ABOVE_RAD_S].min():.1f} rad/s" if v.size else "none")
                for (r, ld), v in resonant.items()
            ),
            tolerance="a peak of ω²·|G| above 10 rad/s in each case",
            ok=ok,
            miss="a case without one",
            test=_CH10 + "test_open_loop_has_damped_resonances_above_10_rad_s",
        )
    )
    worst = max(fr.reference_to_actuator.max() for fr in frequency.values())
    checks.append(
        holds(
            "Figs 10.4/10.5: the closed actuator loop is free of resonant peaks",
            thesis='"The closed actuator position loop is also free of resonant peaks"',
            model=f"largest |L/Lref| = {worst:.4f}",
            tolerance="|L/Lref| ≤ 1.01 everywhere, both robots and loads",
            ok=worst < 1.01,
            miss=f"peaks at {worst:.3f}",
            test=_CH10 + "test_closed_actuator_loop_is_free_of_resonant_peaks",
        )
    )
    for robot in robots:
        unloaded_peak = frequency[(robot, False)].reference_to_endpoint.max()
        loaded_peak = frequency[(robot, True)].reference_to_endpoint.max()
        ok = unloaded_peak > 2.0 and loaded_peak > 1.5 * unloaded_peak
        checks.append(
            holds(
                f"Figs 10.4/10.5, {robot}: resonances reappear at the endpoint, larger loaded",
                thesis='"The resonant peaks reappear in the closed loop response to endpoint '
                "position ... the resonance magnitudes of the loaded case are considerably "
                'larger than the unloaded case"',
                model=f"peak |θ1e/θref| {unloaded_peak:.1f} unloaded, {loaded_peak:.1f} loaded",
                tolerance="unloaded peak > 2; loaded > 1.5× unloaded",
                ok=ok,
                miss="smaller peaks",
                test=_CH10 + "test_resonances_reappear_at_the_endpoint_larger_when_loaded",
            )
        )
    figures = [
        save_figure(
            out_dir,
            "fig10_6_11.png",
            functools.partial(
                plot_chapter10,
                nominal,
                list(sweeps.values()),
                title=f"{params.name}: parallel against serial (figs 10.6–10.11)",
            ),
        ),
        save_figure(
            out_dir,
            "fig10_4_5.png",
            functools.partial(
                plot_frequency_responses,
                list(frequency.values()),
                title=f"{params.name}: frequency responses at 70 in (figs 10.4/10.5)",
            ),
        ),
    ]
    document = chapter10_document(nominal, list(sweeps.values()), list(frequency.values()))
    rows = tuple(
        (
            s["robot"],
            f"{s['load_kg']:.3f}",
            f"{s['step_rad']:.4f}",
            percent(s["endpoint_magnitude"]),
            percent(s["base_magnitude"]),
        )
        for s in document["steps"]
    )
    return Section(
        title="Parallel against serial",
        thesis_ref="ch 10 “Step Response Results” and “Frequency Response”, figs 10.4–10.11; "
        "conclusions 9 and 10",
        checks=checks,
        figures=figures,
        table=Table(
            caption="The nominal 1 in cable steps at 70 in on the linear models (magnitudes: "
            "the first oscillation past the step, of the step)",
            columns=("robot", "load [kg]", "step [rad]", "endpoint", "base"),
            rows=rows,
        ),
        notes=[
            "Studies: spine length 40–80 in; Ka and Kr at ½, 1, 2, 5 and 10 times nominal at "
            "70 in; each unloaded and with 2 lbm."
        ],
    )
