"""Chapter 10: parallel against serial on the linear models (figs 10.4–10.11, "Step Response
Results" and "Frequency Response").

The figures' magnitudes are not printed, so the tests check chapter 10's statements, each one
in the words of the thesis, over the three studies of ``sim.chapter10`` (spine length 40–80 in;
Ka and Kr at ½, 1, 2, 5 and 10 times nominal at 70 in; unloaded and with 2 lbm). Where the
thesis gives a number (the loaded ratio ½ to ⅓) it is the tolerance itself. Two statements the
model does not reproduce are strict xfails with the numbers.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from sim.chapter10 import (
    LOADED_ENDPOINT_RATIO,
    LOADED_KG,
    MEASUREMENT_STEP_RAD,
    RESONANCES_ABOVE_RAD_S,
    SERIAL_WINS_ABOVE_KR,
    SHORT_UNLOADED_LENGTH_M,
    STIFFNESS_SCALES,
    FrequencyResponses,
    Robot,
    Sweep,
    angle_step_rad,
    chapter10_sweeps,
    frequency_responses,
    linear_step,
)
from sim.robot import RobotSettings
from sim.step_response import step_response
from sim.units import inch
from tests.conftest import PARAMS

pytestmark = pytest.mark.reference

ROBOTS: tuple[Robot, Robot] = ("parallel", "serial")
LOADS = (False, True)


@functools.cache
def _sweeps() -> dict[str, Sweep]:
    return {sweep.parameter: sweep for sweep in chapter10_sweeps(PARAMS)}


def _actuator_study() -> Sweep:
    return _sweeps()["actuator_stiffness_scale"]


@functools.cache
def _frequency(robot: Robot, loaded: bool) -> FrequencyResponses:
    return frequency_responses(PARAMS, robot=robot, load_kg=LOADED_KG if loaded else 0.0)


def test_the_step_is_056_rad() -> None:
    """ "Measurement Definitions": 1 in of cable corresponds to θ1 and θ1E displacements of
    approximately .056 radians (at the nominal 70 in; model 0.0564)."""
    assert angle_step_rad(PARAMS, inch(70.0)) == pytest.approx(MEASUREMENT_STEP_RAD, abs=0.0005)


def test_loaded_parallel_endpoint_is_a_half_to_a_third_of_serial() -> None:
    """Conclusions of ch 10 (issue 7): for the loaded cases the parallel endpoint magnitude is
    ½ to ⅓ of the serial one — at every spine length of fig 10.9 (model 0.41–0.49)."""
    sweep = _sweeps()["spine_length_m"]
    parallel = np.array(sweep.endpoint_magnitude[("parallel", True)])
    serial = np.array(sweep.endpoint_magnitude[("serial", True)])
    ratio = parallel / serial
    low, high = LOADED_ENDPOINT_RATIO
    assert np.all(ratio >= low), ratio
    assert np.all(ratio <= high), ratio


@pytest.mark.parametrize(
    "study", ["spine_length_m", "actuator_stiffness_scale", "rod_stiffness_scale"]
)
def test_endpoint_below_base_for_parallel_above_for_serial(study: str) -> None:
    """ "As predicted from the modes: θe is always less than θ1 for the parallel case; while θe
    is always greater than θ1 for the serial case" — in every case of every study, wherever
    the robot oscillates at all (the unloaded serial robot at 40 in does not)."""
    sweep = _sweeps()[study]
    assert sweep.endpoint_against_base("parallel")
    assert sweep.endpoint_against_base("serial")


def test_magnitudes_fall_as_the_spine_shortens() -> None:
    """Fig 10.9: "For both manipulator types and loads the endpoint and base magnitudes
    decrease with decreasing spine length"."""
    sweep = _sweeps()["spine_length_m"]
    for key in sweep.endpoint_magnitude:
        for series in (sweep.endpoint_magnitude[key], sweep.base_magnitude[key]):
            assert np.all(np.diff(series) >= 0.0), (key, series)


def test_parallel_endpoint_beats_serial_except_short_unloaded() -> None:
    """Fig 10.9: "The endpoint magnitudes for the parallel manipulator are less than those of
    the serial manipulator for all spine lengths and loadings except for the unloaded case less
    than 60 inches" — and there (40 in) the serial robot does no worse than the parallel one."""
    sweep = _sweeps()["spine_length_m"]
    lengths_in = [round(v / inch(1.0)) for v in sweep.values]
    for loaded in LOADS:
        parallel = sweep.endpoint_magnitude[("parallel", loaded)]
        serial = sweep.endpoint_magnitude[("serial", loaded)]
        for length, p, s in zip(lengths_in, parallel, serial, strict=True):
            if loaded or inch(length) >= SHORT_UNLOADED_LENGTH_M - 1e-9:
                assert p < s, (loaded, length)
    unloaded_40 = lengths_in.index(40)
    assert (
        sweep.endpoint_magnitude[("serial", False)][unloaded_40]
        <= sweep.endpoint_magnitude[("parallel", False)][unloaded_40]
    )


@pytest.mark.parametrize(
    "study", ["spine_length_m", "actuator_stiffness_scale", "rod_stiffness_scale"]
)
def test_serial_base_magnitude_is_always_smaller(study: str) -> None:
    """Figs 10.9–10.11: "The base magnitudes of the serial manipulator are less than those of
    the parallel manipulator for all spine lengths and loads"; for Ka and Kr "just the opposite
    occurs with the base magnitudes, the serials are smaller than the parallels"."""
    assert _sweeps()[study].below_everywhere("serial", "parallel", base=True)


def test_stiffer_actuators_lower_every_endpoint_magnitude() -> None:
    """Fig 10.10: "For increasing actuator stiffness Ka the end magnitudes decrease for both
    manipulators and loadings", and the parallel one is below the serial one in every case."""
    sweep = _sweeps()["actuator_stiffness_scale"]
    for key, series in sweep.endpoint_magnitude.items():
        assert np.all(np.diff(series) < 0.0), (key, series)
    assert sweep.below_everywhere("parallel", "serial")


def test_stiffer_actuators_help_the_parallel_endpoint_drastically_the_serial_moderately() -> None:
    """Fig 10.10: "In the parallel case the endpoint magnitude can be decreased drastically by
    increasing the actuator stiffness whereas only a moderate improvement can be gained in the
    serial case" — loaded, 10× Ka: parallel to 1% of nominal, serial to 69%. Read as: the
    parallel falls to under a tenth, the serial keeps more than half."""
    assert _actuator_study().stiffening("parallel", True) < 0.1
    assert _actuator_study().stiffening("serial", True) > 0.5


@pytest.mark.xfail(
    strict=True,
    reason="unloaded, 10× Ka takes the serial endpoint magnitude from 13% to 0.4% of the step "
    "(to 3% of nominal), as drastic as the parallel's (5.3% to 0.2%); the thesis' contrast "
    "holds loaded only",
)
def test_stiffer_actuators_help_the_unloaded_serial_endpoint_only_moderately() -> None:
    """Fig 10.10, the same statement unloaded."""
    assert _actuator_study().stiffening("serial", False) > 0.5


def test_stiffer_actuators_help_the_serial_base_drastically_the_parallel_moderately() -> None:
    """Fig 10.10: "increasing actuator stiffness will reduce the serial base magnitude
    drastically but only moderately for the parallel case" — 10× Ka: serial base to under a
    tenth (model 0–8%), parallel keeps more than a quarter (28–50%)."""
    for loaded in LOADS:
        assert _actuator_study().stiffening("serial", loaded, base=True) < 0.1
        assert _actuator_study().stiffening("parallel", loaded, base=True) > 0.25


def test_stiffer_rod_raises_the_parallel_endpoint_and_lowers_the_serial() -> None:
    """Fig 10.11: "For increasing spine stiffness the endpoint magnitude for the parallel
    manipulator increases while the serial decreases, for both loadings", and "again the base
    magnitudes exhibit just the opposite tendency, decreasing for the parallel and increasing
    for serial" — monotonic over ½ to 10 Kr."""
    sweep = _sweeps()["rod_stiffness_scale"]
    for loaded in LOADS:
        assert np.all(np.diff(sweep.endpoint_magnitude[("parallel", loaded)]) > 0.0)
        assert np.all(np.diff(sweep.endpoint_magnitude[("serial", loaded)]) < 0.0)
        assert np.all(np.diff(sweep.base_magnitude[("parallel", loaded)]) < 0.0)
        assert np.all(np.diff(sweep.base_magnitude[("serial", loaded)]) > 0.0)


@pytest.mark.xfail(
    strict=True,
    reason="unloaded at 5× and 10× Kr the parallel endpoint magnitude (6.2%, 6.5%) stays under "
    "the serial's (7.9%, 7.4%): the curves close in but do not cross",
)
def test_unloaded_serial_endpoint_wins_above_5_kr() -> None:
    """Fig 10.11: "the endpoint magnitudes of the parallel manipulator are smaller except in
    the unloaded case for stiffnesses above 5Kr"."""
    sweep = _sweeps()["rod_stiffness_scale"]
    parallel = sweep.endpoint_magnitude[("parallel", False)]
    serial = sweep.endpoint_magnitude[("serial", False)]
    for k, scale in enumerate(STIFFNESS_SCALES):
        if scale > SERIAL_WINS_ABOVE_KR:  # 10 Kr
            assert parallel[k] > serial[k]


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("loaded", LOADS)
def test_open_loop_has_damped_resonances_above_10_rad_s(robot: Robot, loaded: bool) -> None:
    """Figs 10.4/10.5: "frequency response from motor current to cable position show damped
    resonant peaks above 10 r/s for both the loaded and unloaded cases" (the peaks of ω²·|G|,
    ``FrequencyResponses.open_loop_resonances_rad_s``)."""
    peaks = _frequency(robot, loaded).open_loop_resonances_rad_s()
    assert np.any(peaks > RESONANCES_ABOVE_RAD_S), peaks


@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("loaded", LOADS)
def test_closed_actuator_loop_is_free_of_resonant_peaks(robot: Robot, loaded: bool) -> None:
    """Figs 10.4/10.5: "the open loop gain and damping have effectively eliminated the effect
    of these resonances from the actuator position loop. The closed actuator position loop is
    also free of resonant peaks" — |L/Lref| never exceeds 1 by more than 1% (model ≤ 0.6%)."""
    assert _frequency(robot, loaded).reference_to_actuator.max() < 1.01


@pytest.mark.parametrize("robot", ROBOTS)
def test_resonances_reappear_at_the_endpoint_larger_when_loaded(robot: Robot) -> None:
    """Figs 10.4/10.5: "The resonant peaks reappear in the closed loop response to endpoint
    position ... In both parallel and serial cases the resonance magnitudes of the loaded case
    are considerably larger than the unloaded case" — the endpoint's peak is over twice its
    static gain, and loaded at least 1.5 times the unloaded peak (model: parallel 3.4 → 9.9,
    serial 10.2 → 16.3)."""
    unloaded = _frequency(robot, False).reference_to_endpoint.max()
    loaded = _frequency(robot, True).reference_to_endpoint.max()
    assert unloaded > 2.0
    assert loaded > 1.5 * unloaded


def test_linear_model_agrees_with_the_nonlinear_plant_without_gravity() -> None:
    """The chapter 10 linear model against the simulated robot (chapter 7's plant) on the same
    loaded 70 in step through the prefilter: with gravity off — the linear model has none (ch 9:
    "all of the gravity terms will disappear" at the vertical) — the endpoint magnitudes agree
    within 15% (model: 0.188 linear, 0.172 plant; the plant's step is the larger 1 in-on-L1
    endpoint move, and it has friction and amplifier limits the linear model does not). With
    gravity on, the plant's 0.33 is higher: the loaded spine is top-heavy, and the linearization
    drops gravity's negative stiffness, so the thesis' linear models understate the bench robot's
    overshoot."""
    length = inch(70.0)
    linear = linear_step(PARAMS, robot="parallel", spine_length_m=length, load_kg=LOADED_KG)
    weightless = RobotSettings(load_kg=LOADED_KG, gravity=False).validated(PARAMS)
    plant = step_response(PARAMS, axis="x", spine_length_m=length, settings=weightless)
    assert plant.endpoint_magnitude == pytest.approx(linear.endpoint_magnitude, rel=0.15)
    on_the_bench = RobotSettings(load_kg=LOADED_KG).validated(PARAMS)
    bench = step_response(PARAMS, axis="x", spine_length_m=length, settings=on_the_bench)
    assert bench.endpoint_magnitude > 1.5 * linear.endpoint_magnitude
