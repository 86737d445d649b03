"""Chapter 10: the parallel robot against its equivalent serial robot, on the linear models.

Both robots are the closed loops of chapter 9 at the vertical (eq 9.13 for the parallel robot,
Appendix 9.4 and ``sim.serial`` for the serial one), with the calibrated parameters. A step is
chapter 10's "Measurement Definitions" step: 1 in on cable 1, which is the spine-angle step

    Δθ = 1 in · L / (1.5·R·Rb)   (≈ .056 rad at 70 in, as the thesis states),

the least-squares angle of Jc = ∂L/∂θ1 = (R·Rb/L)·(−1, ½, ½) for that cable step. The parallel
robot gets the three cable references Jc·Δθ, the serial robot the joint reference Δθ; both
settle at θ1 = θ1e = Δθ. The step goes through the command prefilter (the single pole of
chapter 6, 6.2 rad/s), as on the robot: the thesis matched these models to the robot's measured
step responses ("Data Match"), which were taken through it. (Without it every magnitude is two
to five times larger and the loaded parallel-to-serial ratio is 0.6–0.7, not chapter 10's ½ to
⅓.) The magnitudes are those of ``sim.step_response``: the first oscillation of θ1e (endpoint)
or θ1 (base) past the step, over the step.

The frequency responses of figs 10.4/10.5 are from the drum force (motor current times the
force constant) to the cable (open loop, eq 9.12), from the reference to the cable (the closed
actuator loop) and from the reference to the endpoint angle θ1e (the closed loop as the
endpoint sees it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import control as ct
import numpy as np

from sim.flexible import (
    COORDINATES,
    cable_position_gain,
    cable_rate_gain,
    closed_loop,
    closed_loop_state_matrix,
    linear_model,
)
from sim.kinematics import FloatArray
from sim.params import RobotParams
from sim.serial import SERIAL_COORDINATES, serial_closed_loop, serial_model
from sim.step_response import overshoot_magnitude
from sim.units import inch, lbm

__all__ = [
    "LOADED_ENDPOINT_RATIO",
    "LOADED_KG",
    "MEASUREMENT_STEP_RAD",
    "NO_OSCILLATION",
    "RESONANCES_ABOVE_RAD_S",
    "SERIAL_WINS_ABOVE_KR",
    "SHORT_UNLOADED_LENGTH_M",
    "STIFFNESS_SCALES",
    "FrequencyResponses",
    "LinearStep",
    "Robot",
    "Sweep",
    "angle_step_rad",
    "chapter10_sweeps",
    "frequency_responses",
    "linear_step",
]

Robot = Literal["parallel", "serial"]
LOADED_KG = lbm(2.0)
"""Chapter 10's loaded case: 2 lbm at the endpoint."""
NOMINAL_SPINE_M = inch(70.0)
"""Chapter 10's nominal spine length."""
SPINE_LENGTHS_M = tuple(inch(v) for v in (40.0, 50.0, 60.0, 70.0, 80.0))
"""The spine-length study (figs 10.6/10.9): from near the shortest spine to the longest."""
NO_OSCILLATION = 1e-3
"""A magnitude below 0.1% of the step: the robot does not oscillate past the step at all."""
STIFFNESS_SCALES = (0.5, 1.0, 2.0, 5.0, 10.0)
"""Multiples of the nominal Ka or Kr in the stiffness studies (figs 10.7/10.8, 10.10/10.11)."""

# Chapter 10's numbers, as tests/reference/test_chapter10_comparison.py and ``spar report``
# compare them.
MEASUREMENT_STEP_RAD = 0.056
""""Measurement Definitions": 1 in of cable corresponds to θ1 and θ1E displacements of
"approximately .056 radians"."""
LOADED_ENDPOINT_RATIO = (1.0 / 3.0, 0.5)
"""Conclusion 9 / ch 10: the cables decrease the endpoint oscillations "by 1/2 to 1/3" from the
equivalent serial robot's (the loaded cases of fig 10.9): parallel over serial, low and high."""
SHORT_UNLOADED_LENGTH_M = inch(60.0)
"""Fig 10.9: the parallel endpoint magnitudes are the smaller "for all spine lengths and loadings
except for the unloaded case less than 60 inches"."""
SERIAL_WINS_ABOVE_KR = 5.0
"""Fig 10.11: "... smaller except in the unloaded case for stiffnesses above 5Kr"."""
RESONANCES_ABOVE_RAD_S = 10.0
"""Figs 10.4/10.5: "damped resonant peaks above 10 r/s"."""


def angle_step_rad(params: RobotParams, spine_length_m: float) -> float:
    """Δθ of a 1 in step on cable 1 at spine length R (module docstring), rad."""
    r, rb = spine_length_m, params.geometry.base_radius_m
    return inch(1.0) * math.hypot(r, rb) / (1.5 * r * rb)


@dataclass(frozen=True, kw_only=True)
class _Loop:
    """A closed loop with state (q̇, q), one input column for the θ1-plane step and the
    indices of θ1 and θ1e in the state."""

    a: FloatArray
    b: FloatArray
    theta1: int
    theta1e: int
    cable: int
    """State index of the moved actuator coordinate (cable L1 or θm)."""
    force_input: FloatArray
    """Input column for a unit actuator force on that coordinate (open loop)."""
    open_a: FloatArray
    """The loop without the position and rate feedback (eq 9.12)."""


def _loop(
    params: RobotParams,
    robot: Robot,
    spine_length_m: float,
    load_kg: float,
    actuator_stiffness_scale: float,
    rod_stiffness_scale: float,
) -> _Loop:
    r, rb = spine_length_m, params.geometry.base_radius_m
    if robot == "parallel":
        model = linear_model(
            params,
            r,
            load_kg,
            actuator_stiffness_scale=actuator_stiffness_scale,
            rod_stiffness_scale=rod_stiffness_scale,
        )
        a3, b3 = closed_loop_state_matrix(
            model,
            position_gain_n_m=cable_position_gain(params),
            rate_gain_n_s_m=cable_rate_gain(params),
        )
        open_a, _ = closed_loop_state_matrix(model, position_gain_n_m=0.0, rate_gain_n_s_m=0.0)
        jc = (r * rb / math.hypot(r, rb)) * np.array([-1.0, 0.5, 0.5])  # Appendix 9.3's ∂L/∂θ1e
        n = len(COORDINATES)
        force = np.zeros(2 * n)
        force[0] = 1.0 / model.mass[0, 0]
        return _Loop(
            a=a3,
            b=b3 @ jc,
            theta1=n + COORDINATES.index("theta1"),
            theta1e=n + COORDINATES.index("theta1e"),
            cable=n + COORDINATES.index("L1"),
            force_input=force,
            open_a=open_a,
        )
    serial = serial_model(
        params,
        r,
        load_kg,
        actuator_stiffness_scale=actuator_stiffness_scale,
        rod_stiffness_scale=rod_stiffness_scale,
    )
    a3s, b3s = serial_closed_loop(serial)
    n = len(SERIAL_COORDINATES)
    no_gain = np.zeros_like(serial.position_gain)
    open_a, _ = closed_loop(
        serial.mass, serial.damping, serial.stiffness, position_gain=no_gain, rate_gain=no_gain
    )
    force = np.zeros(2 * n)
    force[0] = 1.0 / serial.mass[0, 0]
    return _Loop(
        a=a3s,
        b=b3s[:, 0],
        theta1=n + SERIAL_COORDINATES.index("theta1"),
        theta1e=n + SERIAL_COORDINATES.index("theta1e"),
        cable=n + SERIAL_COORDINATES.index("theta_m"),
        force_input=force,
        open_a=open_a,
    )


@dataclass(frozen=True, kw_only=True)
class LinearStep:
    """One chapter 10 step response."""

    robot: Robot
    spine_length_m: float
    load_kg: float
    actuator_stiffness_scale: float
    rod_stiffness_scale: float
    step_rad: float
    t_s: FloatArray
    theta1_rad: FloatArray
    theta1e_rad: FloatArray
    endpoint_magnitude: float
    """First θ1e oscillation past the step, over the step."""
    base_magnitude: float
    """First θ1 oscillation past the step, over the step."""


def linear_step(
    params: RobotParams,
    *,
    robot: Robot,
    spine_length_m: float = NOMINAL_SPINE_M,
    load_kg: float = 0.0,
    actuator_stiffness_scale: float = 1.0,
    rod_stiffness_scale: float = 1.0,
    duration_s: float = 3.0,
    sample_period_s: float = 0.001,
) -> LinearStep:
    """The 1 in cable step of chapter 10, through the prefilter, on the linear closed loop of
    ``robot``."""
    loop = _loop(
        params, robot, spine_length_m, load_kg, actuator_stiffness_scale, rod_stiffness_scale
    )
    step = angle_step_rad(params, spine_length_m)
    corner = params.control.prefilter_rad_s
    n = loop.a.shape[0]
    a = np.zeros((n + 1, n + 1))  # the loop, driven by the prefilter's output (the last state)
    a[:n, :n], a[:n, n], a[n, n] = loop.a, loop.b, -corner
    b = np.zeros((n + 1, 1))
    b[n, 0] = corner * step
    c = np.zeros((2, n + 1))
    c[0, loop.theta1] = c[1, loop.theta1e] = 1.0
    system = ct.ss(a, b, c, np.zeros((2, 1)))
    t = np.arange(0.0, duration_s + 0.5 * sample_period_s, sample_period_s)
    response = ct.step_response(system, timepts=t)
    outputs = np.asarray(response.outputs).reshape(2, -1)  # (outputs, inputs = 1, time)
    theta1, theta1e = outputs[0], outputs[1]
    return LinearStep(
        robot=robot,
        spine_length_m=spine_length_m,
        load_kg=load_kg,
        actuator_stiffness_scale=actuator_stiffness_scale,
        rod_stiffness_scale=rod_stiffness_scale,
        step_rad=step,
        t_s=np.asarray(response.time),
        theta1_rad=theta1,
        theta1e_rad=theta1e,
        endpoint_magnitude=overshoot_magnitude(theta1e, step),
        base_magnitude=overshoot_magnitude(theta1, step),
    )


@dataclass(frozen=True, kw_only=True)
class Sweep:
    """Endpoint and base magnitudes of both robots, loaded and not, along one parameter."""

    parameter: Literal["spine_length_m", "actuator_stiffness_scale", "rod_stiffness_scale"]
    values: tuple[float, ...]
    endpoint_magnitude: dict[tuple[Robot, bool], tuple[float, ...]]
    """(robot, loaded) → magnitude at each value."""
    base_magnitude: dict[tuple[Robot, bool], tuple[float, ...]]

    def below_everywhere(self, lower: Robot, upper: Robot, *, base: bool = False) -> bool:
        """Whether ``lower``'s endpoint (or base) magnitude is below ``upper``'s at every value
        of the study, unloaded and loaded."""
        table = self.base_magnitude if base else self.endpoint_magnitude
        return all(
            low < high
            for loaded in (False, True)
            for low, high in zip(table[(lower, loaded)], table[(upper, loaded)], strict=True)
        )

    def endpoint_against_base(self, robot: Robot) -> bool:
        """Ch 10's "θe is always less than θ1 for the parallel case; while θe is always greater
        than θ1 for the serial case", for ``robot`` at every value, unloaded and loaded; a case
        where neither oscillates at all (:data:`NO_OSCILLATION`) is left out."""
        for loaded in (False, True):
            for end, base in zip(
                self.endpoint_magnitude[(robot, loaded)],
                self.base_magnitude[(robot, loaded)],
                strict=True,
            ):
                holds = end < base if robot == "parallel" else end > base
                if not holds and max(end, base) >= NO_OSCILLATION:
                    return False
        return True

    def stiffening(
        self, robot: Robot, loaded: bool, *, scale: float = 10.0, base: bool = False
    ) -> float:
        """A stiffness study's magnitude at ``scale`` times nominal over its magnitude at
        nominal (figs 10.10/10.11: "drastically" or "moderately")."""
        table = self.base_magnitude if base else self.endpoint_magnitude
        series = table[(robot, loaded)]
        return series[self.values.index(scale)] / series[self.values.index(1.0)]


def chapter10_sweeps(params: RobotParams) -> list[Sweep]:
    """The three studies of figs 10.6–10.11: spine length, actuator stiffness Ka and rod
    stiffness Kr (the stiffness studies at 70 in), each for both robots, unloaded and with
    2 lbm."""
    studies: list[tuple[str, tuple[float, ...]]] = [
        ("spine_length_m", SPINE_LENGTHS_M),
        ("actuator_stiffness_scale", STIFFNESS_SCALES),
        ("rod_stiffness_scale", STIFFNESS_SCALES),
    ]
    sweeps = []
    for parameter, values in studies:
        endpoint: dict[tuple[Robot, bool], tuple[float, ...]] = {}
        base: dict[tuple[Robot, bool], tuple[float, ...]] = {}
        for robot in ("parallel", "serial"):
            for loaded in (False, True):
                steps = [
                    linear_step(
                        params,
                        robot=robot,
                        load_kg=LOADED_KG if loaded else 0.0,
                        **{parameter: value},
                    )
                    for value in values
                ]
                endpoint[(robot, loaded)] = tuple(s.endpoint_magnitude for s in steps)
                base[(robot, loaded)] = tuple(s.base_magnitude for s in steps)
        sweeps.append(
            Sweep(
                parameter=parameter,  # type: ignore[arg-type]
                values=values,
                endpoint_magnitude=endpoint,
                base_magnitude=base,
            )
        )
    return sweeps


@dataclass(frozen=True, kw_only=True)
class FrequencyResponses:
    """Figs 10.4/10.5 for one robot and load: magnitudes over ``omega_rad_s``."""

    robot: Robot
    load_kg: float
    omega_rad_s: FloatArray
    force_to_actuator: FloatArray
    """|L1/F| (m/N) or |θm/Γ| (rad/(N·m)), open loop."""
    reference_to_actuator: FloatArray
    """|L1/L1ref| or |θm/θref|: the closed actuator loop."""
    reference_to_endpoint: FloatArray
    """|θ1e/θref|: the closed loop as the endpoint sees it."""

    def open_loop_resonances_rad_s(self) -> FloatArray:
        """The resonant peaks of the open loop (figs 10.4/10.5), rad/s. Open loop the robot
        floats (no spring to ground), so force to position is a rigid mass's 1/(M·ω²) with the
        resonances on it: they are the local maxima of ω²·|G|."""
        shaped = self.omega_rad_s**2 * self.force_to_actuator
        inner = (shaped[1:-1] > shaped[:-2]) & (shaped[1:-1] > shaped[2:])
        peaks: FloatArray = self.omega_rad_s[1:-1][inner]
        return peaks


def frequency_responses(
    params: RobotParams,
    *,
    robot: Robot,
    load_kg: float = 0.0,
    spine_length_m: float = NOMINAL_SPINE_M,
    omega_rad_s: FloatArray | None = None,
) -> FrequencyResponses:
    """Figs 10.4 (parallel) and 10.5 (serial) at the nominal 70 in spine."""
    loop = _loop(params, robot, spine_length_m, load_kg, 1.0, 1.0)
    omega = np.logspace(0.0, 3.0, 600) if omega_rad_s is None else omega_rad_s
    n = loop.a.shape[0]

    def magnitude(a: FloatArray, b: FloatArray, row: int) -> FloatArray:
        c = np.zeros((1, n))
        c[0, row] = 1.0
        response = ct.frequency_response(ct.ss(a, b.reshape(-1, 1), c, 0.0), omega)
        return np.asarray(response.magnitude).ravel()

    # a unit spine-angle reference: the cable references of the parallel robot are Jc·θref, so
    # cable 1 moves by Jc[0] = −R·Rb/L per radian; normalise the actuator to its own command
    actuator_per_rad = (
        -spine_length_m
        * params.geometry.base_radius_m
        / math.hypot(spine_length_m, params.geometry.base_radius_m)
        if robot == "parallel"
        else 1.0
    )
    return FrequencyResponses(
        robot=robot,
        load_kg=load_kg,
        omega_rad_s=omega,
        force_to_actuator=magnitude(loop.open_a, loop.force_input, loop.cable),
        reference_to_actuator=magnitude(loop.a, loop.b, loop.cable) / abs(actuator_per_rad),
        reference_to_endpoint=magnitude(loop.a, loop.b, loop.theta1e),
    )
