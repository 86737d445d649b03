"""Drives, friction and the stepping of the plant (chapters 5–6, Table 4.1, Appendices 5.1, 6.1).

Each winch drive is a current-mode amplifier driving a DC gearmotor: the amplifier commands
Ksa volts-to-amps times its input (the analog loop: potentiometer error, and the tachometer in
the PD variant), limited to its peak current — folded back to its continuous rating while the
RMS current (over ``foldback_time``) exceeds it — and to what the supply voltage can push
through the hot winding against the back EMF (eq 5.1 with L·di/dt neglected: the 0.85 ms
electrical time constant is far inside the 2 kHz current loop). Torque is Kt·I (eq 5.2),
reflected to the drum surface through the gears. The winding temperature follows the
Appendix 5.1 thermal constants: C dT/dt = I²R(T) − (T − Tamb)/Rth with C = τ/Rth.

The rod stops inelastically at the ends of its stroke (the spine length limits).

Friction is Coulomb with stiction (Karnopp): a drum or the rod that is at rest stays at rest
while the force on it is within the static friction; once moving it feels the lower sliding
friction; a velocity that would change sign within a step stops at zero instead.

The step is semi-implicit Euler with a fixed step. The drums' rate feedback is a stiff damper
(rate gain/drum mass ≈ 4000 s⁻¹), so each drum's velocity update is implicit in its own damping
(linearized backward Euler); every other term is explicit. The fastest oscillatory poles are
the active spine's cable on the rod and its force loop, ≈ 300 rad/s, and the proportional-only
cable loop's 188 rad/s: ω·dt ≤ 0.15 at the 0.5 ms default step, a thirteenth of the method's
stability limit of 2 (``tests/unit/test_plant.py`` checks the step against a four-times-finer
one).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sim.kinematics import FloatArray
from sim.plant import I_R, I_S, N_COORDINATES, PlantConstants, smooth_dynamics

__all__ = [
    "N_DRIVES",
    "OUTPUT_SIZE",
    "OUT_CURRENT",
    "OUT_CURRENT_LIMITED",
    "OUT_SPINE_FORCE",
    "OUT_TENSION",
    "OUT_VOLTAGE",
    "OUT_VOLTAGE_SATURATED",
    "advance",
    "passive_spine_force",
]

N_DRIVES = 4
"""Three cable drives and the active spine's drive."""

# Layout of the ``out`` vector ``advance`` fills with the last step's values.
OUT_TENSION = 0  # 3 cable tensions, N
OUT_SPINE_FORCE = 3  # spine force on the rod, N
OUT_CURRENT = 4  # 4 drive currents, A (the spine's is the pair's total)
OUT_VOLTAGE = 8  # 4 drive voltages, V
OUT_CURRENT_LIMITED = 12  # 4 flags: the current limit cut the command
OUT_VOLTAGE_SATURATED = 16  # 4 flags: the supply voltage cut the current
OUTPUT_SIZE = 20


@njit(cache=True)
def passive_spine_force(c: PlantConstants, spine_length: float) -> float:
    """The accumulator's push on the rod, N: isothermal gas whose volume grows by
    ``passive_force_change`` of its fully-retracted value over the stroke (ch 5)."""
    extension = min(max(spine_length - c.spine_length_min, 0.0), c.stroke)
    k = c.passive_force_change / c.stroke
    return c.passive_force * (1.0 + k * c.passive_reference_extension) / (1.0 + k * extension)


@njit(cache=True)
def _drive(
    c: PlantConstants,
    command_a: float,
    pull_speed: float,
    resistance: float,
    mean_square: float,
    limits: FloatArray,
) -> float:
    """Current after the limits for a drive pulling in at ``pull_speed`` (drum surface, m/s).

    ``limits`` receives (voltage, current-limited flag, voltage-saturated flag,
    d current / d pull_speed). Returns the current, A.
    """
    limit = c.continuous_current if mean_square > c.continuous_current**2 else c.peak_current
    current = min(max(command_a, -limit), limit)
    limited = 1.0 if current != command_a else 0.0
    emf = c.back_emf * c.gear_ratio / c.winch_radius * pull_speed
    voltage = current * resistance + emf
    slope = 0.0
    saturated = 0.0
    if voltage > c.supply_voltage or voltage < -c.supply_voltage:
        supply = c.supply_voltage if voltage > 0.0 else -c.supply_voltage
        current = (supply - emf) / resistance
        voltage = supply
        saturated = 1.0
        slope = -c.back_emf * c.gear_ratio / c.winch_radius / resistance
    limits[0] = voltage
    limits[1] = limited
    limits[2] = saturated
    limits[3] = slope
    return current


@njit(cache=True)
def _friction_step(
    velocity: float,
    force: float,
    mass: float,
    damping: float,
    dt: float,
    static: float,
    sliding: float,
    stick_speed: float,
    stuck: float,
) -> tuple[float, float]:
    """One Karnopp friction step of a body: returns (new velocity, stuck flag)."""
    if stuck > 0.5 or abs(velocity) < stick_speed:
        if abs(force) <= static:
            return 0.0, 1.0
        friction = -sliding if force > 0.0 else sliding
    else:
        friction = -sliding if velocity > 0.0 else sliding
    new = (mass * velocity + dt * (force + friction)) / (mass + dt * damping)
    if velocity != 0.0 and new * velocity < 0.0:
        return 0.0, 1.0
    return new, 0.0


@njit(cache=True)
def advance(
    c: PlantConstants,
    q: FloatArray,
    v: FloatArray,
    temperature: FloatArray,
    mean_square: FloatArray,
    stuck: FloatArray,
    cable_command: FloatArray,
    spine_force_command: float,
    gravity_on: bool,
    active_spine: bool,
    rate_feedback: bool,
    dt: float,
    steps: int,
    out: FloatArray,
) -> None:
    """Advance the plant ``steps`` fixed steps of ``dt`` in place.

    ``q``, ``v`` (9): coordinates and velocities; ``temperature`` (4) winding °C (the spine's
    two motors share one value); ``mean_square`` (4) the amplifiers' RMS² current estimates;
    ``stuck`` (4) friction stick flags of the three drums and the rod. ``cable_command`` (3):
    cable-length references, m; ``spine_force_command``: the active spine's force reference, N.
    ``out`` receives the last step's tensions, spine force, currents, voltages and limit flags
    (layout ``OUT_*``).
    """
    mass = np.empty(N_COORDINATES)
    force = np.empty(N_COORDINATES)
    tension = np.empty(3)
    limits = np.empty(4)
    for _ in range(steps):
        if not active_spine:  # the spine cable hangs slack and follows the rod
            q[I_S] = q[I_R]
            v[I_S] = v[I_R]
        spine_cable = smooth_dynamics(c, q, v, gravity_on, active_spine, mass, force, tension)
        spine_force = spine_cable
        if not active_spine:
            spine_force = passive_spine_force(c, q[I_R])
            force[I_R] += spine_force

        # cable drives: current from the analog loop, its limits, the drum's friction
        for k in range(3):
            resistance = c.resistance * (
                1.0 + c.copper_coefficient * (temperature[k] - c.ambient_temp)
            )
            error = q[k] - cable_command[k]
            command = c.position_gain * error
            if rate_feedback:
                command += c.rate_gain * v[k]
            current = _drive(
                c, command / c.force_constant, -v[k], resistance, mean_square[k], limits
            )
            # −∂F/∂v of the drum's own damping: Beq, plus the tachometer while the amplifier
            # is linear, or the back EMF while the supply voltage limits the current
            damping = c.drum_damping
            if limits[2] > 0.5:
                damping -= c.force_constant * limits[3]
            elif limits[1] < 0.5 and rate_feedback:
                damping += c.rate_gain
            # linearized backward Euler: pass the force less its damping part at v
            net = force[k] - c.force_constant * current - c.drum_damping * v[k] + damping * v[k]
            new_v, stuck[k] = _friction_step(
                v[k],
                net,
                c.drum_mass,
                damping,
                dt,
                c.cable_static_friction,
                c.cable_sliding_friction,
                c.stick_speed,
                stuck[k],
            )
            v[k] = new_v
            out[OUT_CURRENT + k] = current
            out[OUT_VOLTAGE + k] = limits[0]
            out[OUT_CURRENT_LIMITED + k] = limits[1]
            out[OUT_VOLTAGE_SATURATED + k] = limits[2]
            _heat(c, temperature, mean_square, k, current * current * resistance, current, dt)

        # spine drive (active): force loop on the load cell with tachometer damping
        spine_current = 0.0
        if active_spine:
            resistance = (
                0.5
                * c.resistance
                * (1.0 + c.copper_coefficient * (temperature[3] - c.ambient_temp))
            )
            # the reference input is trimmed so that the loop settles on its reference
            trim = 1.0 + 1.0 / (c.active_force_gain * c.force_constant)
            command = c.active_force_gain * (trim * spine_force_command - spine_cable)
            command -= c.active_tach_gain * v[I_S]
            spine_current = _drive(c, command, v[I_S], resistance, mean_square[3], limits)
            out[OUT_VOLTAGE + 3] = limits[0]
            out[OUT_CURRENT_LIMITED + 3] = limits[1]
            out[OUT_VOLTAGE_SATURATED + 3] = limits[2]
            force[I_S] += c.force_constant * spine_current - 2.0 * c.drum_damping * v[I_S]
            per_motor_loss = 0.5 * spine_current**2 * resistance  # each motor carries half
            _heat(c, temperature, mean_square, 3, per_motor_loss, spine_current, dt)
        else:
            out[OUT_VOLTAGE + 3] = 0.0
            out[OUT_CURRENT_LIMITED + 3] = 0.0
            out[OUT_VOLTAGE_SATURATED + 3] = 0.0
            _heat(c, temperature, mean_square, 3, 0.0, 0.0, dt)
        out[OUT_CURRENT + 3] = spine_current

        # the rod slides in the cylinder against the spine friction
        v[I_R], stuck[3] = _friction_step(
            v[I_R],
            force[I_R],
            mass[I_R],
            0.0,
            dt,
            c.spine_static_friction,
            c.spine_sliding_friction,
            c.stick_speed,
            stuck[3],
        )
        # the rod's end stops: fully retracted and fully extended (an inelastic stop)
        if q[I_R] + dt * v[I_R] > c.spine_length_max and v[I_R] > 0.0:
            v[I_R] = (c.spine_length_max - q[I_R]) / dt if q[I_R] < c.spine_length_max else 0.0
        elif q[I_R] + dt * v[I_R] < c.spine_length_min and v[I_R] < 0.0:
            v[I_R] = (c.spine_length_min - q[I_R]) / dt if q[I_R] > c.spine_length_min else 0.0
        for k in range(I_R + 1, N_COORDINATES):
            if k == I_S and not active_spine:
                continue
            v[k] += dt * force[k] / mass[k]
        for k in range(N_COORDINATES):
            q[k] += dt * v[k]

        for i in range(3):
            out[OUT_TENSION + i] = tension[i]
        out[OUT_SPINE_FORCE] = spine_force


@njit(cache=True)
def _heat(
    c: PlantConstants,
    temperature: FloatArray,
    mean_square: FloatArray,
    k: int,
    loss_w: float,
    current: float,
    dt: float,
) -> None:
    """Winding temperature (Appendix 5.1) and the amplifier's RMS² estimate of drive k."""
    capacity = c.thermal_time / c.thermal_resistance  # J/°C
    temperature[k] += (
        dt * (loss_w - (temperature[k] - c.ambient_temp) / c.thermal_resistance) / capacity
    )
    mean_square[k] += dt / c.foldback_time * (current * current - mean_square[k])
