"""``SimulatedRobot``: the thesis' test robot as a stepped plant (chapters 5–9).

Two rates, as on the real robot. The *computer* (chapter 6, "Cable Control Configuration") runs
every ``control_period_s`` (2 ms, the console's 500 Hz tick): it filters the endpoint command
with the single-pole prefilter, turns it into three cable-length references through the
kinematics, and computes the active spine's force reference. The *analog servos and the plant*
run inside :func:`sim.drives.advance` at the physics step (0.5 ms). The robot is deterministic:
the same parameters, settings and commands give the same samples; ``copy()`` is cheap.
"""

from __future__ import annotations

import copy as copy_module
import math
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from scipy.optimize import root

from sim.drives import (
    OUT_CURRENT,
    OUT_CURRENT_LIMITED,
    OUT_SPINE_FORCE,
    OUT_TENSION,
    OUT_VOLTAGE,
    OUT_VOLTAGE_SATURATED,
    OUTPUT_SIZE,
    advance,
    passive_spine_force,
)
from sim.kinematics import (
    FloatArray,
    cable_lengths,
    endpoint_from_cable_lengths,
    endpoint_from_joint,
    joint_from_endpoint,
    tie_points,
)
from sim.params import ParameterError, RobotParams
from sim.plant import (
    I_R,
    I_S,
    I_TH1,
    I_TH1E,
    I_TH2,
    I_TH2E,
    N_COORDINATES,
    PlantConstants,
    plant_constants,
    smooth_dynamics,
)
from sim.presets import thesis
from sim.statics import LoadCase, min_spine_force

__all__ = ["RobotSettings", "SimulatedRobot", "SpineMode", "SpineReference"]

SpineMode = Literal["passive", "active"]
SpineReference = Literal["constant", "minimum"]

PHYSICS_STEP_S = 5e-4
_DRIVE_NAMES = ("cable1", "cable2", "cable3", "spine")
CONTROL_PERIOD_S = 2e-3


@dataclass(frozen=True, kw_only=True)
class RobotSettings:
    """What an operator may change while the robot runs."""

    spine_mode: SpineMode = "passive"
    spine_reference: SpineReference = "constant"
    """Active spine: hold ``spine_force_n``, or track the eq 4.5 minimum plus the margin."""
    spine_force_n: float = 111.20554  # 25 lbf, the thesis' spine force
    load_kg: float = 0.0
    gravity: bool = True
    rate_feedback: bool = True
    """PD cable loops (tachometer on); False: the proportional-only loops of chapter 6."""
    prefilter_rad_s: float | None = None
    """Command prefilter corner; None: the parameter set's (6.2 rad/s)."""

    def validated(self, params: RobotParams) -> RobotSettings:
        if self.spine_mode not in ("passive", "active"):
            raise ParameterError(f"spine_mode {self.spine_mode!r}: accepted passive, active")
        if self.spine_reference not in ("constant", "minimum"):
            raise ParameterError(
                f"spine_reference {self.spine_reference!r}: accepted constant, minimum"
            )
        top = params.spine.active_force_max_n
        if not (0.0 <= self.spine_force_n <= top) or not math.isfinite(self.spine_force_n):
            raise ParameterError(
                f"spine_force_n = {self.spine_force_n:.6g}: accepted 0 ≤ value ≤ {top:.6g} N"
            )
        if not (0.0 <= self.load_kg <= 10.0) or not math.isfinite(self.load_kg):
            raise ParameterError(f"load_kg = {self.load_kg:.6g}: accepted 0 ≤ value ≤ 10 kg")
        if self.prefilter_rad_s is not None and not (0.0 < self.prefilter_rad_s <= 1000.0):
            raise ParameterError(
                f"prefilter_rad_s = {self.prefilter_rad_s:.6g}: accepted 0 < value ≤ 1000 rad/s"
            )
        return self


@dataclass
class _State:
    """The plant's changing state (plain arrays, copied by ``SimulatedRobot.copy``)."""

    q: FloatArray
    v: FloatArray
    temperature_c: FloatArray
    mean_square_a2: FloatArray
    stuck: FloatArray
    setpoint_m: FloatArray
    reference_m: FloatArray
    cable_command_m: FloatArray
    spine_force_command_n: float
    out: FloatArray = field(default_factory=lambda: np.zeros(OUTPUT_SIZE))
    t_s: float = 0.0
    cable_setpoint_m: FloatArray | None = None
    """When set, cable lengths are commanded directly, bypassing the kinematics: the
    prefiltered value, moving toward ``cable_target_m``."""
    cable_target_m: FloatArray | None = None
    reference_spine_speed_m_s: float = 0.0


class SimulatedRobot:
    """The simulated test robot: ``step()`` it, command it, read ``sample()``."""

    def __init__(
        self,
        params: RobotParams | None = None,
        *,
        settings: RobotSettings | None = None,
        endpoint_m: npt.ArrayLike | None = None,
        physics_step_s: float = PHYSICS_STEP_S,
        control_period_s: float = CONTROL_PERIOD_S,
    ) -> None:
        self.params = params if params is not None else thesis()
        if not (0.0 < physics_step_s <= 1e-3):
            raise ParameterError("physics_step_s must be in (0, 1 ms]")
        steps = control_period_s / physics_step_s
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ParameterError("control_period_s must be a whole number of physics steps")
        self.physics_step_s = physics_step_s
        self.control_period_s = control_period_s
        self._steps_per_control = round(steps)
        self._settings = (settings or RobotSettings()).validated(self.params)
        self._constants = plant_constants(self.params, self._settings.load_kg)
        self._ties2d = [
            (float(t[0]), float(t[1])) for t in tie_points(self.params.geometry.base_radius_m)
        ]
        home = np.array(
            [
                0.0,
                0.0,
                0.5
                * (
                    self.params.geometry.spine_length_min_m
                    + self.params.geometry.spine_length_max_m
                ),
            ]
        )
        # False when no static equilibrium exists at the start pose with these settings (e.g.
        # an active spine too weak to hold it): the robot then starts from the rigid guess.
        self.started_at_rest = True
        self._state = self._equilibrium(np.asarray(endpoint_m if endpoint_m is not None else home))

    # ----------------------------------------------------------------------------- settings
    @property
    def settings(self) -> RobotSettings:
        return self._settings

    def configure(self, **changes: Any) -> RobotSettings:
        """Change settings (validated together; nothing changes if any is refused)."""
        new = replace(self._settings, **changes).validated(self.params)
        if new.load_kg != self._settings.load_kg:
            self._constants = plant_constants(self.params, new.load_kg)
        if new.spine_mode == "active" and self._settings.spine_mode == "passive":
            # the spine cable starts slack; the force loop winds it in
            self._state.q[I_S] = self._state.q[I_R]
            self._state.v[I_S] = self._state.v[I_R]
        self._settings = new
        return new

    # ----------------------------------------------------------------------------- commands
    def set_endpoint_setpoint(self, endpoint_m: npt.ArrayLike) -> None:
        """Command the endpoint (m, base frame); the prefilter smooths it."""
        point = np.asarray(endpoint_m, dtype=float)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            raise ValueError("an endpoint setpoint is three finite numbers (m)")
        s = self._state
        if s.cable_setpoint_m is not None:
            # leaving cable-length commands: restart the prefilter where the cables are
            # commanded now, so the command does not jump back to the old endpoint reference
            s.reference_m = endpoint_from_cable_lengths(
                s.cable_command_m, self.params.geometry.base_radius_m
            )
        s.setpoint_m = point.copy()
        s.cable_setpoint_m = None
        s.cable_target_m = None

    def set_cable_length_setpoint(
        self, lengths_m: npt.ArrayLike, *, prefiltered: bool = False
    ) -> None:
        """Command the three cable lengths directly (m), through the prefilter, or — with
        ``prefiltered`` — as the servo references themselves, applied at once: the computer's
        part ran elsewhere (the console of a bridged robot; the emulator's servos take them)."""
        lengths = np.asarray(lengths_m, dtype=float)
        if lengths.shape != (3,) or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
            raise ValueError("a cable-length setpoint is three positive numbers (m)")
        if prefiltered:
            self._state.cable_setpoint_m = lengths.copy()
        elif self._state.cable_setpoint_m is None:
            self._state.cable_setpoint_m = self._state.cable_command_m.copy()
        self._state.cable_target_m = lengths.copy()

    def start(self) -> None:
        """The robot loop begins: nothing to connect in process."""

    def stop(self) -> None:
        """The robot loop ended: nothing to close in process."""

    @property
    def connected(self) -> bool:
        """Always: the simulated robot is in this process."""
        return True

    def on_estop(self) -> None:
        """The console latched its e-stop: the simulated amplifiers stay on and hold."""

    def on_estop_reset(self) -> None:
        """The console's e-stop was reset: nothing to do in the simulation."""

    def set_spine_force_setpoint(self, force_n: float) -> None:
        """The active spine's constant force reference, N."""
        self.configure(spine_force_n=float(force_n))

    # ----------------------------------------------------------------------------- stepping
    @property
    def t_s(self) -> float:
        return self._state.t_s

    def step(self, duration_s: float | None = None) -> None:
        """Advance by ``duration_s`` (default: one control period), in whole control periods."""
        periods = 1 if duration_s is None else max(1, round(duration_s / self.control_period_s))
        for _ in range(periods):
            self._control()
            s = self._state
            advance(
                self._constants,
                s.q,
                s.v,
                s.temperature_c,
                s.mean_square_a2,
                s.stuck,
                s.cable_command_m,
                s.spine_force_command_n,
                self._settings.gravity,
                self._settings.spine_mode == "active",
                self._settings.rate_feedback,
                self.physics_step_s,
                self._steps_per_control,
                s.out,
            )
            s.t_s += self.control_period_s

    def _control(self) -> None:
        """The computer's part: prefilter, kinematics, spine force reference."""
        s = self._state
        corner = self._settings.prefilter_rad_s or self.params.control.prefilter_rad_s
        alpha = 1.0 - math.exp(-corner * self.control_period_s)
        if s.cable_setpoint_m is not None and s.cable_target_m is not None:
            s.cable_setpoint_m += alpha * (s.cable_target_m - s.cable_setpoint_m)
            s.cable_command_m = s.cable_setpoint_m.copy()
            s.reference_spine_speed_m_s = 0.0
        else:
            ref = s.reference_m
            length_before = math.sqrt(ref[0] ** 2 + ref[1] ** 2 + ref[2] ** 2)
            ref += alpha * (s.setpoint_m - ref)
            x, y, z = ref.tolist()
            for i, (tx, ty) in enumerate(self._ties2d):  # Appendix 3.1, three square roots
                s.cable_command_m[i] = math.sqrt((x - tx) ** 2 + (y - ty) ** 2 + z * z)
            s.reference_spine_speed_m_s = (
                math.sqrt(x * x + y * y + z * z) - length_before
            ) / self.control_period_s
        s.spine_force_command_n = self._spine_force_reference(
            s.reference_m, s.reference_spine_speed_m_s
        )

    def _spine_force_reference(self, reference_m: FloatArray, spine_speed_m_s: float) -> float:
        """The active spine's force reference at a reference pose and spine speed, N."""
        spine = self.params.spine
        if self._settings.spine_reference == "minimum":
            needed = float(min_spine_force(self.params, reference_m, self._load_case()))
            # While the spine slews, its tachometer subtracts D·Ṡ from the loop (ch 7: "During
            # slewing the spine tachometer is trying to slow down the spine winch"): feed the
            # same amount forward, D/G per m/s of the reference's spine speed.
            slewing = spine.active_tachometer_gain_a_s_m / spine.active_force_gain
            force = needed + spine.min_force_margin_n + slewing * spine_speed_m_s
        else:
            force = self._settings.spine_force_n
        return min(max(force, 0.0), spine.active_force_max_n)

    def _load_case(self) -> LoadCase:
        return LoadCase.robot(load_mass_kg=self._settings.load_kg, gravity=self._settings.gravity)

    # ----------------------------------------------------------------------------- state
    def copy(self) -> SimulatedRobot:
        """An independent robot in the same state."""
        twin = copy_module.copy(self)
        twin._state = copy_module.deepcopy(self._state)
        return twin

    def reset(self, endpoint_m: npt.ArrayLike | None = None) -> None:
        """Back to rest at ``endpoint_m`` (default: where the reference is now), t = 0."""
        point = self._state.reference_m if endpoint_m is None else np.asarray(endpoint_m, float)
        self._state = self._equilibrium(point)

    @property
    def endpoint_m(self) -> FloatArray:
        """Where the endpoint is, m."""
        q = self._state.q
        return endpoint_from_joint([q[I_R], q[I_TH1E], q[I_TH2E]])

    def sample(self) -> dict[str, Any]:
        """One telemetry sample (the DESIGN.md fields the robot knows), SI units.

        Built from plain floats: it runs once per console tick, so it stays cheap.
        """
        s, m = self._state, self.params.motor
        out = s.out.tolist()
        q = s.q.tolist()
        temps = s.temperature_c.tolist()
        endpoint = self.endpoint_m.tolist()
        reference = s.reference_m.tolist()
        error = [e - r for e, r in zip(endpoint, reference, strict=True)]
        tensions = out[OUT_TENSION : OUT_TENSION + 3]
        currents = out[OUT_CURRENT : OUT_CURRENT + 4]
        limited = [f > 0.5 for f in out[OUT_CURRENT_LIMITED : OUT_CURRENT_LIMITED + 4]]
        saturated = [f > 0.5 for f in out[OUT_VOLTAGE_SATURATED : OUT_VOLTAGE_SATURATED + 4]]
        hot = [
            m.resistance_ohm * (1.0 + m.copper_temp_coefficient_1_c * (t - m.ambient_temp_c))
            for t in temps
        ]
        losses = [i * i * r for i, r in zip(currents, hot, strict=True)]
        losses[3] *= 0.5  # the spine's two motors in parallel: each carries half the current
        motor_w, spine_w = losses[0] + losses[1] + losses[2], losses[3]
        warnings: list[str] = []
        faults: list[str] = []
        fault_at = m.winding_temp_max_c - m.winding_temp_fault_margin_c
        continuous = m.continuous_current_a
        for k, name in enumerate(_DRIVE_NAMES):
            if temps[k] >= fault_at:
                faults.append(f"thermal_fault:{name}")
            per_motor = 0.5 if k == 3 else 1.0
            if math.sqrt(max(float(s.mean_square_a2[k]), 0.0)) * per_motor > continuous:
                warnings.append(f"thermal_warning:{name}")
            if limited[k] or saturated[k]:
                warnings.append(f"amplifier_saturation:{name}")
        slack = [t <= 0.0 for t in tensions]
        warnings += [f"slack:cable{i + 1}" for i, loose in enumerate(slack) if loose]
        active = self._settings.spine_mode == "active"
        return {
            "t_s": s.t_s,
            "setpoint_m": s.setpoint_m.tolist(),
            "reference_m": reference,
            "endpoint_m": endpoint,
            "endpoint_error_m": math.sqrt(error[0] ** 2 + error[1] ** 2 + error[2] ** 2),
            "endpoint_error_vec_m": error,
            "cable_length_cmd_m": s.cable_command_m.tolist(),
            "cable_length_m": q[0:3],
            "cable_speed_m_s": s.v[0:3].tolist(),
            "cable_tension_n": tensions,
            "cable_slack": slack,
            "motor_current_a": currents[0:3],
            "motor_voltage_v": out[OUT_VOLTAGE : OUT_VOLTAGE + 3],
            "motor_temp_c": temps[0:3],
            "spine_motor_current_a": currents[3],
            "spine_motor_temp_c": temps[3],
            "spine_mode": self._settings.spine_mode,
            "spine_force_cmd_n": (
                s.spine_force_command_n
                if active
                else float(passive_spine_force(self._constants, q[I_R]))
            ),
            "spine_force_n": out[OUT_SPINE_FORCE],
            "spine_length_m": q[I_R],
            "theta1_rad": q[I_TH1],
            "theta2_rad": q[I_TH2],
            "theta1e_rad": q[I_TH1E],
            "theta2e_rad": q[I_TH2E],
            "motor_power_w": motor_w,
            "spine_power_w": spine_w,
            "power_w": motor_w + spine_w,
            "current_limited": limited[0:3],
            "voltage_saturated": saturated[0:3],
            "warnings": warnings,
            "faults": faults,
        }

    # ----------------------------------------------------------------------------- start
    def _equilibrium(self, endpoint_m: FloatArray) -> _State:
        """The state at rest at ``endpoint_m``, static equilibrium solved without friction."""
        p, c = self.params, self._constants
        point = np.array(endpoint_m, dtype=float)
        joint = joint_from_endpoint(point)
        command = cable_lengths(point, p.geometry.base_radius_m)
        active = self._settings.spine_mode == "active"
        spine_force = self._spine_force_reference(point, 0.0)
        gravity = self._settings.gravity
        q0 = np.array([*command, joint[0], joint[1], joint[2], joint[1], joint[2], joint[0]])

        def residual(unknown: FloatArray) -> FloatArray:
            q = q0.copy()
            q[:8] = unknown
            if active:
                q[I_S] = q[I_R] + spine_force / c.spine_cable_stiffness
            return _static_force(c, q, command, gravity, active)

        solution = root(residual, q0[:8], method="hybr", options={"xtol": 1e-12})
        self.started_at_rest = bool(solution.success)
        q = q0.copy()
        if solution.success:
            q[:8] = solution.x
        q[I_S] = q[I_R] + (spine_force / c.spine_cable_stiffness if active else 0.0)
        state = _State(
            q=q,
            v=np.zeros(N_COORDINATES),
            temperature_c=np.full(4, p.motor.ambient_temp_c),
            mean_square_a2=np.zeros(4),
            stuck=np.ones(4),
            setpoint_m=point.copy(),
            reference_m=point.copy(),
            cable_command_m=command,
            spine_force_command_n=spine_force if active else 0.0,
        )
        # fill the outputs (tensions, currents, ...) for this instant without moving the state
        advance(
            c,
            q.copy(),
            state.v.copy(),
            state.temperature_c.copy(),
            state.mean_square_a2.copy(),
            state.stuck.copy(),
            command,
            state.spine_force_command_n,
            gravity,
            active,
            self._settings.rate_feedback,
            self.physics_step_s,
            1,
            state.out,
        )
        return state


def _static_force(
    c: PlantConstants, q: FloatArray, command: FloatArray, gravity: bool, active: bool
) -> FloatArray:
    """Net generalized force at rest (no friction): plant forces, drive forces, spine force."""
    mass = np.empty(N_COORDINATES)
    force = np.empty(N_COORDINATES)
    tension = np.empty(3)
    smooth_dynamics(c, q, np.zeros(N_COORDINATES), gravity, active, mass, force, tension)
    force[:3] -= c.position_gain * (q[:3] - command)
    if not active:
        force[I_R] += passive_spine_force(c, q[I_R])
    return force[:8].copy()
