"""The flexible robot's springs and masses, and its linear model at the vertical (chapter 9).

The lumped model of fig 9.3: three cable drives (drum mass on a spring Ka to the endpoint), the
rod as a bending spring Kr between the spine's base angles (θ1, θ2) and the endpoint's angles
(θ1e, θ2e), an endpoint mass Me (the load and 23% of the rod) and the spine's inertia about the
pivot. Generalized coordinates in Appendix 9.3's order::

    q = (L1, L2, L3, R, θ1e, θ2e, θ1, θ2)

where Li is the cable a drum has paid out (what its potentiometer reads), R the spine length,
θ1e, θ2e the angles of the line from the pivot to the endpoint and θ1, θ2 the gimbal angles.

The springs follow from the hardware, so they change with spine length as the physics says:

- Ka(L) = 1 / ((L + lead)/EA + 1/k_drive): the cable's axial stiffness over its free length
  (tie point to endpoint plus the lead to the drum) in series with the drive's own compliance;
- Kr(R) = R² / c(R), with c the lateral compliance at the endpoint: the rod overhung on two
  supports (gland at the cylinder top and the piston inside, which are closer together the
  further the rod is out), l²(l + s)/(3·EI), in series with the cylinder's bending,
  (a³/3 + a²l + a·l²)/EI_c (a: cylinder above the pivot, l: rod out of it, s: rod inside it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim import springs
from sim.kinematics import FloatArray
from sim.params import RobotParams

__all__ = [
    "COORDINATES",
    "LinearModel",
    "SpineInertia",
    "cable_drive_stiffness",
    "cable_position_gain",
    "cable_rate_gain",
    "closed_loop",
    "closed_loop_state_matrix",
    "cylinder_top_m",
    "linear_model",
    "rod_bending_stiffness",
    "rod_ei_n_m2",
    "spine_inertia",
]

COORDINATES = ("L1", "L2", "L3", "R", "theta1e", "theta2e", "theta1", "theta2")
"""Names of the generalized coordinates, Appendix 9.3's order."""


def cable_drive_stiffness(params: RobotParams, cable_length_m: npt.ArrayLike) -> FloatArray:
    """Ka of one cable drive at a tie-point-to-endpoint cable length, N/m."""
    s = params.structure
    lengths = np.asarray(cable_length_m, dtype=float)
    result: FloatArray = np.vectorize(
        lambda length: springs.cable_drive_stiffness(
            length, s.cable_lead_m, s.cable_axial_stiffness_n, s.drive_stiffness_n_m
        )
    )(lengths)
    return result


def cylinder_top_m(params: RobotParams) -> float:
    """Distance of the cylinder's top (the rod's gland) above the pivot, m."""
    m = params.masses
    return m.cylinder_length_m - m.cylinder_pivot_offset_m


def rod_ei_n_m2(params: RobotParams) -> float:
    """E·I of the round steel rod, N·m²."""
    s = params.structure
    return s.rod_youngs_modulus_pa * math.pi * s.rod_diameter_m**4 / 64.0


def rod_bending_stiffness(params: RobotParams, spine_length_m: float) -> float:
    """Kr: moment about the pivot per radian of θe − θ, N·m/rad (see module docstring)."""
    m = params.masses
    return float(
        springs.rod_bending_stiffness(
            spine_length_m,
            cylinder_top_m(params),
            m.rod_length_m,
            m.rod_tip_to_endpoint_m,
            rod_ei_n_m2(params),
            params.structure.cylinder_bending_stiffness_n_m2,
        )
    )


@dataclass(frozen=True, kw_only=True)
class SpineInertia:
    """The masses of the flexible model at one spine length (Appendices 9.1–9.3)."""

    endpoint_mass_kg: float
    """Me: the load and the endpoint share of the rod."""
    radial_mass_kg: float
    """Mass moving with Ṙ: the whole rod and the load (Appendix 9.3 M(4,4) = Mr + Me)."""
    transverse_inertia_kg_m2: float
    """About the pivot, across the spine: cylinder, counterweight and the rest of the rod."""
    gravity_moment_kg_m: float
    """Σ m·d of the base body along the spine axis (Mp·Lc1 − Mcw·d + Mr'·Lc2)."""
    rod_rest_kg: float
    """The rod's mass not lumped at the endpoint (Mr' = (1 − 23%)·Mr)."""


def spine_inertia(params: RobotParams, spine_length_m: float, load_kg: float) -> SpineInertia:
    """Masses and inertias at spine length R with a load at the endpoint."""
    m, s = params.masses, params.structure
    rod_rest = (1.0 - s.endpoint_rod_fraction) * m.rod_mass_kg
    rod_cg = m.rod_cg_m(spine_length_m)
    cylinder = m.cylinder_mass_kg * (m.cylinder_length_m**2 / 12.0 + m.cylinder_cg_m**2)
    counterweight = m.counterweight_mass_kg * m.counterweight_offset_m**2
    rod = rod_rest * (m.rod_length_m**2 / 12.0 + rod_cg**2)
    return SpineInertia(
        endpoint_mass_kg=load_kg + s.endpoint_rod_fraction * m.rod_mass_kg,
        radial_mass_kg=m.rod_mass_kg + load_kg,
        transverse_inertia_kg_m2=cylinder + counterweight + rod,
        gravity_moment_kg_m=(
            m.cylinder_mass_kg * m.cylinder_cg_m
            - m.counterweight_mass_kg * m.counterweight_offset_m
            + rod_rest * rod_cg
        ),
        rod_rest_kg=rod_rest,
    )


def cable_position_gain(params: RobotParams) -> float:
    """Kps = K02·Klv·Ksa·Kf: drum force per metre of cable-length error, N/m (App. 6.1)."""
    c = params.control
    return (
        c.position_amplifier_gain
        * c.position_sensor_v_m
        * params.amplifier.transconductance_a_v
        * params.motor.force_constant_n_a
    )


def cable_rate_gain(params: RobotParams) -> float:
    """K03·Kv·Ksa·Kf = Kol·Kfv: drum force per m/s of cable speed, N·s/m (App. 6.1, eq 6.5).

    Appendix 6.1 also prints Kvs = Kv·K02·Ksa·Gr·Kt/Rw = 177 lbf/(in/s), which multiplies the
    tachometer by K02 instead of K03 (the K03·Kv/K02 of its own Kfv); with it the PD loop's real
    poles would be 19 and 1865 rad/s, not the 44 and 790 rad/s of figs 6.5/6.6, which this
    value, 80 lbf/(in/s), gives.
    """
    c = params.control
    return (
        c.rate_amplifier_gain
        * c.tachometer_v_s_m
        * params.amplifier.transconductance_a_v
        * params.motor.force_constant_n_a
    )


@dataclass(frozen=True, kw_only=True)
class LinearModel:
    """M q̈ + B q̇ + K q = Q at the vertical (eqs 9.8 and 9.12; Appendix 9.3)."""

    spine_length_m: float
    mass: FloatArray
    """(8, 8) diagonal mass matrix."""
    stiffness: FloatArray
    """(8, 8) symmetric stiffness matrix."""
    damping: FloatArray
    """(8, 8) structural damping (Ka → Ba, Kr → Br) plus Beq on the drums."""
    cable_stiffness_n_m: float
    rod_stiffness_n_m_rad: float


def linear_model(
    params: RobotParams,
    spine_length_m: float,
    load_kg: float = 0.0,
    *,
    actuator_stiffness_scale: float = 1.0,
    rod_stiffness_scale: float = 1.0,
) -> LinearModel:
    """Appendix 9.3's matrices for a vertical spine of length R with a load.

    The scales multiply Ka and Kr (and with them Ba and Br): chapter 10's stiffness studies."""
    r = spine_length_m
    rb = params.geometry.base_radius_m
    length = math.hypot(r, rb)
    ka = actuator_stiffness_scale * float(cable_drive_stiffness(params, length))
    kr = rod_stiffness_scale * rod_bending_stiffness(params, r)
    inertia = spine_inertia(params, r, load_kg)

    def springs(a: float, b: float) -> FloatArray:
        """The Appendix 9.3 stiffness pattern with cable term a and rod term b."""
        k = np.zeros((8, 8))
        for i in range(3):
            k[i, i] = a
            k[i, 3] = k[3, i] = -a * r / length
        k[3, 3] = 3.0 * a * r**2 / length**2
        k[0, 4] = k[4, 0] = a * r * rb / length
        k[1, 4] = k[4, 1] = k[2, 4] = k[4, 2] = -a * r * rb / (2.0 * length)
        k[1, 5] = k[5, 1] = -math.sqrt(3.0) * a * r * rb / (2.0 * length)
        k[2, 5] = k[5, 2] = -k[1, 5]
        k[4, 4] = k[5, 5] = 1.5 * a * r**2 * rb**2 / length**2 + b
        k[6, 6] = k[7, 7] = b
        k[4, 6] = k[6, 4] = k[5, 7] = k[7, 5] = -b
        return k

    s = params.structure
    damping = springs(ka * s.cable_damping_time_s, kr * s.rod_damping_time_s)
    damping[:3, :3] += np.eye(3) * params.motor.viscous_damping_n_s_m
    me = inertia.endpoint_mass_kg
    mass = np.diag(
        [
            params.motor.drum_mass_kg,
            params.motor.drum_mass_kg,
            params.motor.drum_mass_kg,
            inertia.radial_mass_kg,
            me * r**2,
            me * r**2,
            inertia.transverse_inertia_kg_m2,
            inertia.transverse_inertia_kg_m2,
        ]
    )
    return LinearModel(
        spine_length_m=r,
        mass=mass,
        stiffness=springs(ka, kr),
        damping=damping,
        cable_stiffness_n_m=ka,
        rod_stiffness_n_m_rad=kr,
    )


def closed_loop_state_matrix(
    model: LinearModel, *, position_gain_n_m: float, rate_gain_n_s_m: float
) -> tuple[FloatArray, FloatArray]:
    """(A3, B3) of eqs 9.13/9.14 with state (q̇, q) and input the three cable-length references.

    The gain matrices Kp, Kv of Appendix 9.3 act on the drum coordinates only.
    """
    return closed_loop(
        model.mass,
        model.damping,
        model.stiffness,
        position_gain=np.full(3, position_gain_n_m),
        rate_gain=np.full(3, rate_gain_n_s_m),
    )


def closed_loop(
    mass: FloatArray,
    damping: FloatArray,
    stiffness: FloatArray,
    *,
    position_gain: FloatArray,
    rate_gain: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """(A, B) of M q̈ + B q̇ + K q = Q closed by position and rate loops on the first
    ``len(position_gain)`` coordinates (the actuators), state (q̇, q), inputs their references:
    eqs 9.13/9.14 for either robot; zero gains give the open loop of eq 9.12."""
    n, k = mass.shape[0], len(position_gain)
    m_inv = np.linalg.inv(mass)
    kp = np.zeros((n, n))
    kv = np.zeros((n, n))
    kp[:k, :k] = np.diag(position_gain)
    kv[:k, :k] = np.diag(rate_gain)
    a = np.block(
        [
            [-m_inv @ (damping + kv), -m_inv @ (stiffness + kp)],
            [np.eye(n), np.zeros((n, n))],
        ]
    )
    b = np.zeros((2 * n, k))
    b[:n, :] = m_inv[:, :k] * position_gain
    return a, b
