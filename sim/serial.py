"""The "dynamically equivalent" serial robot of chapter 9 and Appendix 9.4.

A 2 DOF arm with the parallel robot's spine: a base rotation θ1 driven through an actuator
spring Kθ by a motor θm, the same rod spring Kr to the endpoint angle θ1e, the same endpoint mass
Me, and the rod translation R on a rigid actuator. Generalized coordinates in Appendix 9.4's
order::

    q = (θm, R, θ1, θ1e)

Everything that is the cable drives' in the parallel robot is reflected to the joint through the
cable-length Jacobian at the vertical, Jc = ∂L/∂θ1 = (R·Rb/L)·(−1, ½, ½) (Appendix 3.1): the
actuator stiffness Kθ = Jcᵀ Ka Jc (eq 9.15), and in the same way the drums' mass, their viscous
damping Beq, the structural damping Ba and the loop gains Kps, Kvs ("the same loop gains
reflected to the joint", issue 7). R is driven by the three drums' position loops reflected
through ∂L/∂R = R/L; Appendix 9.4 puts no spring on it. "No actuator mass has been added to the
spine" (chapter 9), and the endpoint is a point mass (Appendix 9.4's Ie = 0).

The serial robot is the parallel one's rival in chapter 10, so its model is built from the same
calibrated parameters (``docs/calibration.md``), never refitted to Table 9.3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.flexible import (
    cable_drive_stiffness,
    cable_position_gain,
    cable_rate_gain,
    closed_loop,
    rod_bending_stiffness,
    spine_inertia,
)
from sim.kinematics import FloatArray
from sim.modes import Mode, oscillatory_modes
from sim.params import RobotParams

__all__ = [
    "SERIAL_COORDINATES",
    "TABLE_9_3_HZ",
    "TABLE_9_3_TOLERANCE",
    "SerialModel",
    "serial_closed_loop",
    "serial_model",
    "serial_modes",
]

SERIAL_COORDINATES = ("theta_m", "R", "theta1", "theta1e")
"""Names of the serial robot's generalized coordinates, Appendix 9.4's order."""

TABLE_9_3_HZ = {60.0: (6.2, 10.0), 70.0: (4.4, 8.5), 80.0: (3.1, 7.7)}
"""Table 9.3, serial analytic modal frequencies (spine length in → mode 1, mode 2 Hz)."""
TABLE_9_3_TOLERANCE = 0.25
"""Relative tolerance on Table 9.3 (the issue's ±25% for a prediction: the serial robot is never
fitted to it)."""


@dataclass(frozen=True, kw_only=True)
class SerialModel:
    """M q̈ + B q̇ + K q = Q of Appendix 9.4 and the joint loop gains, at spine length R."""

    spine_length_m: float
    mass: FloatArray
    """(4, 4) diagonal: reflected drum inertia, Mr + Me, spine inertia, Me·R² (kg·m², kg)."""
    stiffness: FloatArray
    """(4, 4): Kθ between θm and θ1, Kr between θ1 and θ1e (N·m/rad)."""
    damping: FloatArray
    """(4, 4): Bθ = Kθ·τa and Br = Kr·τr in the same pattern, plus the reflected Beq on θm."""
    position_gain: FloatArray
    """(2,): Kps reflected to θm (N·m/rad) and to R (N/m)."""
    rate_gain: FloatArray
    """(2,): Kvs reflected to θm (N·m·s/rad) and to R (N·s/m)."""
    joint_stiffness_n_m_rad: float
    """Kθ = Jcᵀ Ka Jc (eq 9.15)."""
    rod_stiffness_n_m_rad: float


def serial_model(
    params: RobotParams,
    spine_length_m: float,
    load_kg: float = 0.0,
    *,
    actuator_stiffness_scale: float = 1.0,
    rod_stiffness_scale: float = 1.0,
) -> SerialModel:
    """Appendix 9.4's matrices for the equivalent serial robot at spine length R with a load.

    The scales multiply Ka and Kr (chapter 10's stiffness studies, figs 10.7/10.8)."""
    r, rb = spine_length_m, params.geometry.base_radius_m
    length = math.hypot(r, rb)
    ka = actuator_stiffness_scale * float(cable_drive_stiffness(params, length))
    kr = rod_stiffness_scale * rod_bending_stiffness(params, r)
    inertia = spine_inertia(params, r, load_kg)
    to_joint = 1.5 * (r * rb / length) ** 2  # Jcᵀ Jc: three cables, (R·Rb/L)²·(1 + ¼ + ¼)
    to_radial = 3.0 * (r / length) ** 2  # three cables, (∂L/∂R)² = (R/L)²
    k_theta = to_joint * ka  # eq 9.15

    def springs(theta: float, rod: float) -> FloatArray:
        k = np.zeros((4, 4))
        k[0, 0], k[0, 2], k[2, 0] = theta, -theta, -theta
        k[2, 2], k[2, 3], k[3, 2], k[3, 3] = rod + theta, -rod, -rod, rod
        return k

    s, m = params.structure, params.motor
    damping = springs(k_theta * s.cable_damping_time_s, kr * s.rod_damping_time_s)
    damping[0, 0] += to_joint * m.viscous_damping_n_s_m
    mass = np.diag(
        [
            to_joint * m.drum_mass_kg,
            inertia.radial_mass_kg,
            inertia.transverse_inertia_kg_m2,
            inertia.endpoint_mass_kg * r**2,
        ]
    )
    kps, kvs = cable_position_gain(params), cable_rate_gain(params)
    return SerialModel(
        spine_length_m=r,
        mass=mass,
        stiffness=springs(k_theta, kr),
        damping=damping,
        position_gain=np.array([to_joint * kps, to_radial * kps]),
        rate_gain=np.array([to_joint * kvs, to_radial * kvs]),
        joint_stiffness_n_m_rad=k_theta,
        rod_stiffness_n_m_rad=kr,
    )


def serial_closed_loop(
    model: SerialModel, *, rate_feedback: bool = True
) -> tuple[FloatArray, FloatArray]:
    """(A3s, B3s) of chapter 9's serial closed loop, state (q̇, q), inputs the θm and R
    references (rad, m)."""
    return closed_loop(
        model.mass,
        model.damping,
        model.stiffness,
        position_gain=model.position_gain,
        rate_gain=model.rate_gain if rate_feedback else np.zeros_like(model.rate_gain),
    )


def serial_modes(
    params: RobotParams, spine_length_m: float, *, load_kg: float = 0.0, rate_feedback: bool = True
) -> list[Mode]:
    """The equivalent serial robot's closed-loop oscillatory modes, ascending in frequency
    (Table 9.3, fig 9.5). Shapes are keyed by :data:`SERIAL_COORDINATES`."""
    a3, _ = serial_closed_loop(
        serial_model(params, spine_length_m, load_kg), rate_feedback=rate_feedback
    )
    return oscillatory_modes(a3, SERIAL_COORDINATES)
