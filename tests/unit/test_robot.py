"""``SimulatedRobot``: friction, heating, drive limits, determinism, settings and the spine
modes (thesis chapters 5–7, Appendices 5.1 and 6.1).

Each test drives the robot through its public commands and checks the samples against what
the thesis' constants predict independently (the thermal equation, the statics, Boyle's law)
or against a second run of the robot.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from sim.drives import passive_spine_force
from sim.flexible import cable_drive_stiffness, cable_position_gain
from sim.kinematics import (
    FloatArray,
    cable_lengths,
    endpoint_from_spherical,
    jacobian_cable_to_endpoint,
)
from sim.params import ParameterError, RobotParams, with_overrides
from sim.robot import RobotSettings, SimulatedRobot
from sim.statics import LoadCase, solve_statics

Sample = dict[str, Any]


def _run(robot: SimulatedRobot, duration_s: float) -> list[Sample]:
    """Step ``robot`` for ``duration_s``, one sample per control period."""
    samples = []
    for _ in range(round(duration_s / robot.control_period_s)):
        robot.step()
        samples.append(robot.sample())
    return samples


# ------------------------------------------------------------------------------ friction


def test_a_drum_at_rest_stays_stuck_until_the_command_breaks_it_away(
    params: RobotParams,
) -> None:
    """Table 4.1's static friction (3.2 lbf at the drum) holds a drum at rest: with no command
    change for 1 s every drum's stick flag stays set and its cable length does not move by a
    single bit. A command change whose loop force Kps·ΔL is half the breakaway force still
    leaves drum 1 stuck; three times the breakaway force moves it.

    The half-breakaway change is what shows friction holding: a frictionless drum would
    follow it (by ≈ 12 µm, the loop's Kps = 5.8e5 N/m against 6 N); the start alone is an
    equilibrium to an ulp and would not move either way, but its stick flags are the friction
    model's state and must stay set.
    """
    robot = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.524])
    start = np.array(robot._state.q[:3])
    for _ in range(500):
        robot.step()
        assert np.all(robot._state.stuck[:3] == 1.0)
    np.testing.assert_array_equal(robot._state.q[:3], start)
    np.testing.assert_array_equal(robot._state.v[:3], 0.0)

    breakaway_m = params.friction.cable_static_n / cable_position_gain(params)
    command = np.array(robot.sample()["cable_length_cmd_m"])
    robot.set_cable_length_setpoint(command + np.array([0.5 * breakaway_m, 0.0, 0.0]))
    _run(robot, 1.0)
    assert robot._state.stuck[0] == 1.0
    np.testing.assert_array_equal(robot._state.q[:3], start)

    robot.set_cable_length_setpoint(command + np.array([3.0 * breakaway_m, 0.0, 0.0]))
    _run(robot, 1.0)
    assert robot._state.q[0] > start[0] + breakaway_m


def _ramp_drum_speed(params: RobotParams, *, rate_feedback: bool) -> tuple[FloatArray, FloatArray]:
    """Drum 1's speed and stick flag over 3 s of a 1.27e-2 m/s (0.5 in/s) ramp of the endpoint
    toward tie point I at a constant 1.524 m spine length, from the vertical, through the
    default prefilter; samples after the first 0.5 s (the prefilter's lag transient). On the
    way it checks that the drum's mean speed is the cable command's (within 10%): whatever the
    loop, the drum follows the ramp on average."""
    r = 1.524
    robot = SimulatedRobot(
        params, endpoint_m=[0.0, 0.0, r], settings=RobotSettings(rate_feedback=rate_feedback)
    )
    speed, stuck, command, times = [], [], [], []
    for _ in range(1500):
        x = 1.27e-2 * robot.t_s
        robot.set_endpoint_setpoint([x, 0.0, math.sqrt(r * r - x * x)])
        robot.step()
        sample = robot.sample()
        speed.append(sample["cable_speed_m_s"][0])
        stuck.append(robot._state.stuck[0])
        command.append(sample["cable_length_cmd_m"][0])
        times.append(sample["t_s"])
    later = np.array(times) > 0.5
    t = np.array(times)[later]
    cmd = np.array(command)[later]
    command_speed = (cmd[-1] - cmd[0]) / (t[-1] - t[0])
    speeds = np.array(speed)[later]
    assert float(np.mean(speeds)) == pytest.approx(command_speed, rel=0.1)  # both follow
    return speeds, np.array(stuck)[later]


def test_proportional_loop_jitters_along_a_slow_ramp(params: RobotParams) -> None:
    """Chapter 6: with the proportional-only cable loop the drum "jittered along" a slow
    ramp: static friction holds it until the position error has built up Kps·e above the
    breakaway force, then it lurches, overshoots the lower sliding friction and sticks again.
    Over 0.5–3 s drum 1 is at exactly zero speed in more than 20% of the samples and its
    speed varies more than it averages (coefficient of variation > 0.5); its mean speed is
    still the command's (within 10%), so it does follow the ramp."""
    speeds, _ = _ramp_drum_speed(params, rate_feedback=False)
    assert float(np.mean(speeds == 0.0)) > 0.2
    assert float(np.std(speeds) / abs(np.mean(speeds))) > 0.5


def test_tachometer_loop_follows_a_slow_ramp_smoothly(params: RobotParams) -> None:
    """Chapter 6: the tachometer (PD) loop follows the same ramp smoothly: its rate gain is a
    stiff damper that meets the friction with a small speed error instead of sticking, so after
    the first 0.5 s drum 1 never sticks and its speed's coefficient of variation is below
    0.05 (a tenth of the proportional loop's bound above)."""
    speeds, stuck = _ramp_drum_speed(params, rate_feedback=True)
    assert not np.any(stuck > 0.5)
    assert not np.any(speeds == 0.0)
    assert float(np.std(speeds) / abs(np.mean(speeds))) < 0.05


# ------------------------------------------------------------------------------ heating


THERMAL_TIME_S = 20.0


@pytest.fixture(scope="module")
def hot_run(params: RobotParams) -> tuple[RobotParams, list[Sample]]:
    """8 s holding 1 kg at R = 2 m tilted 40° away from tie point I (cable 1 carries ≈ 86 N,
    ≈ 2 A, twice the motor's continuous rating), with the winding's thermal time constant cut
    from Appendix 5.1's 12 min to 20 s so the winding heats through the fault in seconds."""
    fast = with_overrides(params, {"motor.thermal_time_constant_s": THERMAL_TIME_S})
    endpoint = endpoint_from_spherical(2.0, math.radians(40.0), math.pi)
    robot = SimulatedRobot(fast, endpoint_m=endpoint, settings=RobotSettings(load_kg=1.0))
    return fast, _run(robot, 8.0)


def test_winding_heats_at_the_appendix_5_1_rate(hot_run: tuple[RobotParams, list[Sample]]) -> None:
    """Appendix 5.1's thermal constants: C dT/dt = I²R(T) − (T − Tamb)/Rth with C = τ/Rth and
    R(T) = R(Tamb)·(1 + α(T − Tamb)). The temperature rise of winding 1 over 0.5 s, from
    ambient and again from 5 s on, equals the integral of that right-hand side over the
    sampled current and temperature, within 5%.

    The current is steady here (the drums stick), so sampling it every 2 ms costs nothing; 5%
    is the margin for a step-to-step current ripple. It is far below a wrong term: at 5 s
    (≈ 115 °C) the copper's resistance rise adds 35% to the heating and the cooling takes
    24% of it, so leaving out either is ≥ 24% off, and C = τ instead of τ/Rth is 17 times off.
    """
    params, samples = hot_run
    m = params.motor
    capacity = m.thermal_time_constant_s / m.thermal_resistance_c_w
    t = np.array([0.0] + [s["t_s"] for s in samples])
    temp = np.array([m.ambient_temp_c] + [s["motor_temp_c"][0] for s in samples])
    current = np.array(
        [samples[0]["motor_current_a"][0]] + [s["motor_current_a"][0] for s in samples]
    )
    assert current.min() > 1.5 * m.continuous_current_a  # a large steady current
    rise = temp - m.ambient_temp_c
    resistance = m.resistance_ohm * (1.0 + m.copper_temp_coefficient_1_c * rise)
    rate = (current**2 * resistance - rise / m.thermal_resistance_c_w) / capacity
    for start_s in (0.0, 5.0):
        a = int(np.argmin(np.abs(t - start_s)))
        b = int(np.argmin(np.abs(t - (start_s + 0.5))))
        predicted = float(np.trapezoid(rate[a : b + 1], t[a : b + 1]))
        assert temp[b] - temp[a] == pytest.approx(predicted, rel=0.05)


def test_thermal_warning_when_the_rms_current_passes_the_continuous_rating(
    hot_run: tuple[RobotParams, list[Sample]],
) -> None:
    """``thermal_warning:cable1`` appears when the RMS current (the amplifier's estimate over
    its fold-back time) first exceeds the motor's continuous rating √((Tmax − Tamb)/(Rth·R))
    (≈ 1.04 A), not before, and stays. The RMS is recomputed here from the sampled currents
    with the same first-order filter; the first warning may differ from that crossing by one
    sample (the robot's filter runs at the 0.5 ms physics step, this one at the 2 ms control
    period).
    Cables 2 and 3 carry ≈ 0.2 A and never warn."""
    params, samples = hot_run
    dt = samples[1]["t_s"] - samples[0]["t_s"]
    mean_square, rms = 0.0, []
    for s in samples:
        i = s["motor_current_a"][0]
        mean_square += dt / params.amplifier.foldback_time_constant_s * (i * i - mean_square)
        rms.append(math.sqrt(mean_square))
    crossing = int(np.argmax(np.array(rms) > params.motor.continuous_current_a))
    warned = np.array(["thermal_warning:cable1" in s["warnings"] for s in samples])
    assert crossing > 10  # the RMS takes time to build up: the check is of the timing
    first = int(np.argmax(warned))
    assert abs(first - crossing) <= 1
    assert warned[first:].all()
    assert not any("thermal_warning:cable2" in s["warnings"] for s in samples)
    assert not any("thermal_warning:cable3" in s["warnings"] for s in samples)


def test_thermal_fault_when_the_winding_passes_the_fault_temperature(
    hot_run: tuple[RobotParams, list[Sample]],
) -> None:
    """``thermal_fault:cable1`` appears in the first sample whose winding temperature reaches
    ``winding_temp_max_c − winding_temp_fault_margin_c`` (145 °C), never before, and stays
    while the winding is that hot; the other windings stay cool and fault-free."""
    params, samples = hot_run
    m = params.motor
    fault_at = m.winding_temp_max_c - m.winding_temp_fault_margin_c
    temp = np.array([s["motor_temp_c"][0] for s in samples])
    faulted = np.array(["thermal_fault:cable1" in s["faults"] for s in samples])
    assert temp[-1] > fault_at > temp[0]  # the run crosses the fault temperature
    np.testing.assert_array_equal(faulted, temp >= fault_at)
    assert all(s["faults"] == [] or s["faults"] == ["thermal_fault:cable1"] for s in samples)


def test_the_spine_drives_two_motors_sharing_its_current(params: RobotParams) -> None:
    """The active spine's drum has two motors in parallel (ch 5); its reported current is the
    pair's total I, each winding carrying I/2. Held at 120 N (I ≈ 2.9 A, below the
    amplifier's 3 A) with the 20 s thermal time constant, the spine winding heats at the
    Appendix 5.1 rate of one motor carrying I/2 (within 5%, from ambient and from 2.5 s on,
    as for the cable drives); ``spine_power_w`` is both windings' copper loss, 2·(I/2)²·R(T),
    and ``power_w`` adds it to the cables'; ``thermal_warning:spine`` appears when the
    per-motor RMS, I/2·√(1 − exp(−t/τ)), passes the motor's continuous rating (1.04 A), at
    t = −τ·ln(1 − (2·Ic/I)²) ≈ 1.45 s, within two samples. Counting the total current as one
    motor's would heat 4 times as fast and warn at ≈ 0.3 s."""
    m = params.motor
    fast = with_overrides(params, {"motor.thermal_time_constant_s": THERMAL_TIME_S})
    robot = SimulatedRobot(
        fast,
        endpoint_m=[0.0, 0.0, 1.778],
        settings=RobotSettings(spine_mode="active", spine_force_n=120.0),
    )
    samples = _run(robot, 3.0)
    t = np.array([0.0] + [s["t_s"] for s in samples])
    temp = np.array([m.ambient_temp_c] + [s["spine_motor_temp_c"] for s in samples])
    total = np.array([s["spine_motor_current_a"] for s in samples])
    per_motor = 0.5 * np.concatenate([total[:1], total])
    assert 2.0 * m.continuous_current_a < total.min() < params.amplifier.continuous_current_a
    rise = temp - m.ambient_temp_c
    resistance = m.resistance_ohm * (1.0 + m.copper_temp_coefficient_1_c * rise)
    capacity = THERMAL_TIME_S / m.thermal_resistance_c_w
    rate = (per_motor**2 * resistance - rise / m.thermal_resistance_c_w) / capacity
    for start_s in (0.0, 2.5):
        a = int(np.argmin(np.abs(t - start_s)))
        b = int(np.argmin(np.abs(t - (start_s + 0.5))))
        predicted = float(np.trapezoid(rate[a : b + 1], t[a : b + 1]))
        assert temp[b] - temp[a] == pytest.approx(predicted, rel=0.05)

    for k, sample in enumerate(samples):
        both = 2.0 * per_motor[k + 1] ** 2 * resistance[k + 1]
        assert sample["spine_power_w"] == pytest.approx(both, rel=1e-9)
        assert sample["power_w"] == pytest.approx(
            sample["motor_power_w"] + sample["spine_power_w"], rel=1e-12
        )

    warned = np.array(["thermal_warning:spine" in s["warnings"] for s in samples])
    expected_s = -fast.amplifier.foldback_time_constant_s * math.log(
        1.0 - (2.0 * m.continuous_current_a / total[0]) ** 2
    )
    first = int(np.argmax(warned))
    assert samples[first]["t_s"] == pytest.approx(expected_s, abs=2.0 * robot.control_period_s)
    assert warned[first:].all()


# ------------------------------------------------------------------------------ drive limits


def test_fast_large_step_hits_the_current_limit_and_the_supply_voltage(
    params: RobotParams,
) -> None:
    """A 0.1 m step of the spine length through a 1000 rad/s prefilter, and 40 ms later the
    step back, ask for more than the drives have. The current never exceeds the amplifier's
    peak (10 A) and the voltage never exceeds the ±30 V supply (1e-9 V for rounding), and
    both limits act. The flags mean what they say: a voltage-saturated drive sits exactly at
    the supply voltage, an unsaturated one below it, a drive with neither flag below the peak
    current, and a drive only current-limited exactly at the peak.

    Why the step back: 10 A through the 4.69 Ω winding needs 47 V, more than the supply, so
    the peak is reachable only while the drum is back-driven (its back EMF, 41.6 V per m/s
    at the drum, subtracting from the voltage). The step back brakes drums that the spine is
    pulling out at ≈ 0.7 m/s: there the peak limit alone cuts the current.
    """
    amp = params.amplifier
    robot = SimulatedRobot(
        params, endpoint_m=[0.0, 0.0, 1.778], settings=RobotSettings(prefilter_rad_s=1000.0)
    )
    robot.step(0.1)
    samples = _commanded(robot, [0.0, 0.0, 1.878], 0.04) + _commanded(robot, [0.0, 0.0, 1.778], 1.0)
    current = np.abs([s["motor_current_a"] for s in samples])
    voltage = np.abs([s["motor_voltage_v"] for s in samples])
    limited = np.array([s["current_limited"] for s in samples])
    saturated = np.array([s["voltage_saturated"] for s in samples])
    assert current.max() <= amp.peak_current_a
    assert voltage.max() <= amp.supply_voltage_v + 1e-9
    assert saturated.any()
    only_limited = limited & ~saturated
    assert only_limited.any()
    np.testing.assert_allclose(current[only_limited], amp.peak_current_a, rtol=1e-12)
    np.testing.assert_allclose(voltage[saturated], amp.supply_voltage_v, rtol=1e-12)
    assert np.all(voltage[~saturated] < amp.supply_voltage_v)
    assert np.all(current[~limited & ~saturated] < amp.peak_current_a)
    assert samples[-1]["endpoint_error_m"] < 0.01  # and the robot got back


def test_amplifier_folds_back_to_its_continuous_rating(params: RobotParams) -> None:
    """The active spine at its largest force (35 lbf) needs ≈ 3.75 A, more than the
    amplifier's 3 A continuous rating. Until the amplifier's RMS estimate (first order over
    ``foldback_time_constant_s``) passes 3 A the current is what the force needs; from the
    moment it passes (for a constant current I at t = −τ·ln(1 − 3²/I²) ≈ 2.05 s; within two
    samples, the estimate being a discrete filter) the current is held at exactly 3 A, the
    drive reports ``amplifier_saturation:spine`` and the spine force falls to what 3 A gives,
    Kf·3 A (2%: the loop's own settling)."""
    amp = params.amplifier
    robot = SimulatedRobot(
        params,
        endpoint_m=[0.0, 0.0, 1.778],
        settings=RobotSettings(spine_mode="active", spine_force_n=params.spine.active_force_max_n),
    )
    samples = _run(robot, 3.0)
    current = np.array([s["spine_motor_current_a"] for s in samples])
    warned = np.array(["amplifier_saturation:spine" in s["warnings"] for s in samples])
    needed = current[0]
    assert needed > 1.2 * amp.continuous_current_a
    # the RMS² estimate under a constant current I is I²·(1 − exp(−t/τ)); it passes 3² at
    expected_s = -amp.foldback_time_constant_s * math.log(
        1.0 - amp.continuous_current_a**2 / needed**2
    )
    first = int(np.argmax(warned))
    assert samples[first]["t_s"] == pytest.approx(expected_s, abs=2.0 * robot.control_period_s)
    np.testing.assert_allclose(current[: first - 1], needed, rtol=1e-9)
    np.testing.assert_array_equal(current[first + 1 :], amp.continuous_current_a)
    assert warned[first:].all()
    held = params.motor.force_constant_n_a * amp.continuous_current_a
    assert samples[-1]["spine_force_n"] == pytest.approx(held, rel=0.02)


# ------------------------------------------------------------------------------ determinism


def _commanded(robot: SimulatedRobot, setpoint: list[float], duration_s: float) -> list[Sample]:
    robot.set_endpoint_setpoint(setpoint)
    return _run(robot, duration_s)


def test_same_commands_give_identical_samples(params: RobotParams) -> None:
    """The robot is deterministic: two robots built alike and commanded alike give equal
    samples, field by field and bit for bit, through a move that stirs friction, the drive
    limits, slack cables and the active spine."""
    settings = RobotSettings(spine_mode="active", prefilter_rad_s=50.0)
    a = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.6], settings=settings)
    b = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.6], settings=settings)
    first = _commanded(a, [0.2, 0.1, 1.55], 0.4) + _commanded(a, [0.0, -0.1, 1.7], 0.2)
    second = _commanded(b, [0.2, 0.1, 1.55], 0.4) + _commanded(b, [0.0, -0.1, 1.7], 0.2)
    assert first == second
    assert first[-1]["endpoint_m"] != first[0]["endpoint_m"]  # it moved


def test_copy_is_independent_of_the_original(params: RobotParams) -> None:
    """A ``copy()`` given other commands diverges without touching the original: the
    original, continued as planned, samples exactly as a robot that was never copied."""
    original = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.6])
    untouched = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.6])
    _commanded(original, [0.1, 0.0, 1.6], 0.2)
    _commanded(untouched, [0.1, 0.0, 1.6], 0.2)
    twin = original.copy()
    twin.configure(spine_mode="active", spine_force_n=60.0)
    diverged = _commanded(twin, [-0.2, 0.1, 1.5], 0.3)
    kept = _run(original, 0.3)
    assert kept == _run(untouched, 0.3)
    assert original.settings.spine_mode == "passive"
    assert diverged[-1]["endpoint_m"] != kept[-1]["endpoint_m"]


def test_reset_returns_to_rest_at_the_given_point(params: RobotParams) -> None:
    """``reset(point)`` puts the clock back to 0 and the robot at rest at ``point``, in the
    very state a robot built there starts in (the reset robot then samples like the fresh one);
    the endpoint is at the point to within the cables' stretch under the spine force (≈ 5 mm
    at the vertical, < 1 cm). ``reset()`` without a point rests where the reference is."""
    robot = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.6])
    _commanded(robot, [0.15, 0.05, 1.65], 0.5)
    point = [0.05, -0.1, 1.7]
    robot.reset(point)
    assert robot.t_s == 0.0
    fresh = SimulatedRobot(params, endpoint_m=point)
    np.testing.assert_array_equal(robot._state.q, fresh._state.q)
    np.testing.assert_array_equal(robot._state.v, 0.0)
    assert robot.sample()["setpoint_m"] == point
    assert float(np.linalg.norm(np.subtract(robot.endpoint_m, point))) < 0.01
    assert _run(robot, 0.1) == _run(fresh, 0.1)

    reference = list(robot.sample()["reference_m"])
    robot.reset()
    assert robot.t_s == 0.0
    assert robot.sample()["setpoint_m"] == reference


# ------------------------------------------------------------------------------ settings


def test_unknown_spine_mode_is_refused_and_nothing_changes(params: RobotParams) -> None:
    """``configure(spine_mode='hydraulic')`` raises ``ParameterError`` naming the setting and
    the accepted values, and a refused change (even alongside a valid one) leaves every
    setting as it was."""
    robot = SimulatedRobot(params)
    before = robot.settings
    with pytest.raises(ParameterError, match="spine_mode") as refused:
        robot.configure(spine_mode="hydraulic", spine_force_n=50.0)
    assert "'hydraulic'" in str(refused.value)
    assert "passive" in str(refused.value)
    assert "active" in str(refused.value)
    assert robot.settings == before


def test_spine_force_above_the_maximum_is_refused_and_nothing_changes(
    params: RobotParams,
) -> None:
    """A spine force above ``spine.active_force_max_n`` (35 lbf, short of the rod's buckling
    load) is refused with a message naming ``spine_force_n`` and the maximum; switching to
    the active spine in the same call does not happen either."""
    robot = SimulatedRobot(params)
    before = robot.settings
    top = params.spine.active_force_max_n
    with pytest.raises(ParameterError, match="spine_force_n") as refused:
        robot.configure(spine_mode="active", spine_force_n=top + 1.0)
    assert f"{top:.6g}" in str(refused.value)
    assert robot.settings == before
    robot.configure(spine_force_n=top)  # the maximum itself is accepted
    assert robot.settings.spine_force_n == top


# ------------------------------------------------------------------------------ spine modes


def _accumulator_force(params: RobotParams, spine_length_m: float) -> float:
    """Ch 5's passive spine from the parameters alone: an isothermal gas spring (p·V constant)
    whose volume grows by ``passive_force_change`` of its fully-retracted value over the stroke,
    scaled to ``passive_force_n`` at the reference extension."""
    sp = params.spine
    extension = min(max(spine_length_m - params.geometry.spine_length_min_m, 0.0), sp.stroke_m)
    volume = 1.0 + sp.passive_force_change * extension / sp.stroke_m
    reference = 1.0 + sp.passive_force_change * sp.passive_reference_extension_m / sp.stroke_m
    return sp.passive_force_n * reference / volume


def test_spine_mode_switches_at_run_time(params: RobotParams) -> None:
    """Passive → active at 80 N: within 1 s the load cell force is 80 N within 2% (the trimmed
    force loop settles on its reference). Active → passive: the spine force is the
    accumulator's at the present spine length within 2% (Boyle's law from the parameters,
    and ``sim.drives.passive_spine_force``), and it differs from 80 N by more than the 2%,
    so each switch is seen."""
    robot = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.778])
    _run(robot, 0.2)
    robot.configure(spine_mode="active", spine_force_n=80.0)
    active = _run(robot, 1.0)
    assert active[-1]["spine_mode"] == "active"
    assert active[-1]["spine_force_n"] == pytest.approx(80.0, rel=0.02)

    robot.configure(spine_mode="passive")
    passive = _run(robot, 1.0)[-1]
    length = passive["spine_length_m"]
    expected = _accumulator_force(params, length)
    assert expected == pytest.approx(
        float(passive_spine_force(robot._constants, length)), rel=1e-12
    )
    assert passive["spine_mode"] == "passive"
    assert passive["spine_force_n"] == pytest.approx(expected, rel=0.02)
    assert abs(expected - 80.0) > 0.1 * 80.0


def test_zero_gravity_holds_a_tilted_endpoint(params: RobotParams) -> None:
    """Switching gravity off at a 40° tilt (R = 1.778 m, passive spine), the endpoint stays
    where commanded: after 2 s its error is below 1 cm and within 1 mm of what the statics
    predict. In zero gravity the cables balance the spine force alone (all three taut at any
    tilt: the pivot is inside the tie-point triangle); each cable then stands longer than its
    command by t/Ka (its own stretch) plus t/Kps (the loop's position error), and the
    endpoint is off by J_cable→endpoint of that (≈ 8 mm). 1 mm covers the spine's static
    friction (6.7 N against the 110 N spine force, ≈ 6% of the tensions)."""
    endpoint = endpoint_from_spherical(1.778, math.radians(40.0), 0.3)
    robot = SimulatedRobot(params, endpoint_m=endpoint)
    robot.configure(gravity=False)
    final = _run(robot, 2.0)[-1]
    error = np.array(final["endpoint_error_vec_m"])
    assert float(np.linalg.norm(error)) < 0.01

    rb = params.geometry.base_radius_m
    force = _accumulator_force(params, final["spine_length_m"])
    tension = np.array(
        solve_statics(params, endpoint, LoadCase.weightless(), spine_force_n=force).cable_tension_n
    )
    assert tension.min() > 0.0
    lengths = cable_lengths(endpoint, rb)
    longer = tension / cable_drive_stiffness(params, lengths) + tension / cable_position_gain(
        params
    )
    predicted = jacobian_cable_to_endpoint(lengths, rb) @ longer
    assert float(np.linalg.norm(error - predicted)) < 1e-3
    assert final["cable_speed_m_s"] == [0.0, 0.0, 0.0]  # at rest, not drifting


# ------------------------------------------------------------------------------ commands


def test_switching_from_cable_to_endpoint_commands_is_bumpless(params: RobotParams) -> None:
    """After moving the robot with cable-length commands, commanding the endpoint where it
    now is must not move the cable commands by more than one prefilter step.

    ``set_cable_length_setpoint`` starts its prefilter from the present cable command, and
    ``set_endpoint_setpoint`` restarts the endpoint prefilter from the pose the cable commands
    describe; without that (the first version) cable 1's command jumped 2 cm in 2 ms back
    toward the old pose. One prefilter step of a 2 cm change is 1.2% of it
    (α = 1 − e^(−6.2·0.002)); the bound is 1 mm."""
    robot = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.778])
    command = np.array(robot.sample()["cable_length_cmd_m"])
    robot.set_cable_length_setpoint(command + np.array([0.02, 0.0, 0.0]))
    before = _run(robot, 2.0)[-1]
    robot.set_endpoint_setpoint(before["endpoint_m"])
    robot.step()
    after = robot.sample()
    jump = np.subtract(after["cable_length_cmd_m"], before["cable_length_cmd_m"])
    assert float(np.abs(jump).max()) < 1e-3


def test_first_sample_shows_the_robot_at_rest_and_taut(params: RobotParams) -> None:
    """Before the first step the sample already carries the equilibrium's tensions and spine
    force (not zeros that read as three slack cables)."""
    robot = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.778])
    first = robot.sample()
    assert robot.started_at_rest
    assert min(first["cable_tension_n"]) > 10.0
    assert not any(first["cable_slack"])
    assert first["warnings"] == []
    assert first["spine_force_n"] > 100.0
    robot.step()
    assert robot.sample()["cable_tension_n"] == pytest.approx(first["cable_tension_n"], rel=0.01)


def test_rod_stops_at_the_end_of_its_stroke(params: RobotParams) -> None:
    """Paying all three cables out far beyond the reach: the passive spine pushes the rod to
    its end stop at the maximum spine length and no further."""
    robot = SimulatedRobot(params, endpoint_m=[0.0, 0.0, 1.9])
    command = np.array(robot.sample()["cable_length_cmd_m"])
    robot.set_cable_length_setpoint(command + 0.3)
    lengths = [s["spine_length_m"] for s in _run(robot, 2.0)]
    assert max(lengths) <= params.geometry.spine_length_max_m + 1e-12
    assert lengths[-1] == pytest.approx(params.geometry.spine_length_max_m, abs=1e-9)
