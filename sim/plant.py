"""The nonlinear flexible plant (Appendix 9.2) with its drives, friction and controllers.

Equations of motion are derived here from the energies, not copied from the appendix (whose
printed terms have typos). Generalized coordinates, Appendix 9.3's order plus the active
spine's drive cable::

    q = (L1, L2, L3, R, θ1e, θ2e, θ1, θ2, S)

Li is the cable drum i has paid out, R the spine length, (θ1e, θ2e) the angles of the line from
the pivot to the endpoint, (θ1, θ2) the gimbal angles and S the spine drive cable's position
(its stretch is S − R). With M(q) diagonal,

    T = ½ Σ md L̇i² + ½ (Mr + m) Ṙ² + ½ Me R² (θ̇2e² + sin²θ2e θ̇1e²)
        + ½ (Jt(R) sin²θ2 + Ja cos²θ2) θ̇1² + ½ Jt(R) θ̇2² + ½ ms Ṡ²
    U = Σ ½ Ka(Lie) (Lie − Li)²₊ + ½ Kr(R) ((θ1e − θ1)² + (θ2e − θ2)²) + ½ ks (S − R)²₊
        + g (W(R) cosθ1 sinθ2 + Me R cosθ1e sinθ2e)

(Lie: the tie point to endpoint distance at (R, θ1e, θ2e); (x)₊ = max(x, 0): a cable only
pulls; W(R) = Mp Lc1 − Mcw d + Mr' Lc2(R); Jt(R) the spine's transverse inertia), and
Lagrange's equations give M_kk q̈_k = Q_k − ∂U/∂q_k − Σ_j ∂M_kk/∂q_j q̇_j q̇_k
+ ½ Σ_j ∂M_jj/∂q_k q̇_j². Structural damping (eq 9.12) acts on each cable's stretch rate and
on the rod's bending rate.

The code is plain scalar Python over float arrays, compiled by numba; with numba's JIT
disabled (``NUMBA_DISABLE_JIT=1``) the very same functions run interpreted, and that run is the
reference the compiled kernel is tested against.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from sim.flexible import (
    cable_position_gain,
    cable_rate_gain,
    cylinder_top_m,
    rod_ei_n_m2,
    spine_inertia,
)
from sim.kinematics import FloatArray
from sim.params import RobotParams
from sim.springs import cable_drive_stiffness, rod_bending_stiffness

__all__ = [
    "N_COORDINATES",
    "PlantConstants",
    "energy",
    "plant_constants",
    "smooth_dynamics",
]

N_COORDINATES = 9
I_R, I_TH1E, I_TH2E, I_TH1, I_TH2, I_S = 3, 4, 5, 6, 7, 8


class PlantConstants(NamedTuple):
    """Every number the plant needs, SI, for one parameter set and load (numba-friendly)."""

    base_radius: float
    drum_mass: float
    drum_damping: float
    radial_mass: float
    endpoint_mass: float
    rod_rest_mass: float
    rod_cg_offset: float
    """Lc2(R) = R − rod_cg_offset."""
    transverse_inertia_fixed: float
    """Jt(R) = transverse_inertia_fixed + Mr'·Lc2(R)²."""
    axial_inertia: float
    base_gravity_moment_fixed: float
    """W(R) = base_gravity_moment_fixed + Mr'·Lc2(R)."""
    gravity: float
    cable_ea: float
    cable_lead: float
    drive_stiffness: float
    cable_damping_time: float
    rod_ei: float
    cylinder_ei: float
    cylinder_top: float
    rod_length: float
    rod_tip_offset: float
    rod_damping_time: float
    spine_drum_mass: float
    spine_cable_stiffness: float
    force_constant: float
    position_gain: float
    rate_gain: float
    transconductance: float
    supply_voltage: float
    peak_current: float
    continuous_current: float
    foldback_time: float
    back_emf: float
    resistance: float
    copper_coefficient: float
    ambient_temp: float
    thermal_resistance: float
    thermal_time: float
    gear_ratio: float
    winch_radius: float
    cable_static_friction: float
    cable_sliding_friction: float
    spine_static_friction: float
    spine_sliding_friction: float
    stick_speed: float
    passive_force: float
    passive_reference_extension: float
    passive_force_change: float
    stroke: float
    spine_length_min: float
    spine_length_max: float
    active_force_gain: float
    active_tach_gain: float


def plant_constants(params: RobotParams, load_kg: float) -> PlantConstants:
    """Flatten ``params`` (and the load at the endpoint) for the plant functions."""
    m, s, mo, amp, fr, sp = (
        params.masses,
        params.structure,
        params.motor,
        params.amplifier,
        params.friction,
        params.spine,
    )
    inertia = spine_inertia(params, params.geometry.spine_length_max_m, load_kg)
    rod_cg_offset = m.rod_tip_to_endpoint_m + 0.5 * m.rod_length_m
    rod_rest = inertia.rod_rest_kg
    cylinder = m.cylinder_mass_kg * (m.cylinder_length_m**2 / 12.0 + m.cylinder_cg_m**2)
    counterweight = m.counterweight_mass_kg * m.counterweight_offset_m**2
    # The spine's inertia about its own axis: cylinder wall at the bore radius (1 1/8 in bore).
    axial = m.cylinder_mass_kg * (0.5 * 1.125 * 0.0254) ** 2
    return PlantConstants(
        base_radius=params.geometry.base_radius_m,
        drum_mass=mo.drum_mass_kg,
        drum_damping=mo.viscous_damping_n_s_m,
        radial_mass=inertia.radial_mass_kg,
        endpoint_mass=inertia.endpoint_mass_kg,
        rod_rest_mass=rod_rest,
        rod_cg_offset=rod_cg_offset,
        transverse_inertia_fixed=cylinder + counterweight + rod_rest * m.rod_length_m**2 / 12.0,
        axial_inertia=axial,
        base_gravity_moment_fixed=(
            m.cylinder_mass_kg * m.cylinder_cg_m
            - m.counterweight_mass_kg * m.counterweight_offset_m
        ),
        gravity=params.environment.gravity_m_s2,
        cable_ea=s.cable_axial_stiffness_n,
        cable_lead=s.cable_lead_m,
        drive_stiffness=s.drive_stiffness_n_m,
        cable_damping_time=s.cable_damping_time_s,
        rod_ei=rod_ei_n_m2(params),
        cylinder_ei=s.cylinder_bending_stiffness_n_m2,
        cylinder_top=cylinder_top_m(params),
        rod_length=m.rod_length_m,
        rod_tip_offset=m.rod_tip_to_endpoint_m,
        rod_damping_time=s.rod_damping_time_s,
        spine_drum_mass=sp.active_drum_mass_kg,
        spine_cable_stiffness=sp.active_cable_stiffness_n_m,
        force_constant=mo.force_constant_n_a,
        position_gain=cable_position_gain(params),
        rate_gain=cable_rate_gain(params),
        transconductance=amp.transconductance_a_v,
        supply_voltage=amp.supply_voltage_v,
        peak_current=amp.peak_current_a,
        continuous_current=amp.continuous_current_a,
        foldback_time=amp.foldback_time_constant_s,
        back_emf=mo.back_emf_v_s_rad,
        resistance=mo.resistance_ohm,
        copper_coefficient=mo.copper_temp_coefficient_1_c,
        ambient_temp=mo.ambient_temp_c,
        thermal_resistance=mo.thermal_resistance_c_w,
        thermal_time=mo.thermal_time_constant_s,
        gear_ratio=mo.gear_ratio,
        winch_radius=mo.winch_radius_m,
        cable_static_friction=fr.cable_static_n,
        cable_sliding_friction=fr.cable_sliding_n,
        spine_static_friction=fr.spine_static_n,
        spine_sliding_friction=fr.spine_sliding_n,
        stick_speed=fr.stick_speed_m_s,
        passive_force=sp.passive_force_n,
        passive_reference_extension=sp.passive_reference_extension_m,
        passive_force_change=sp.passive_force_change,
        stroke=sp.stroke_m,
        spine_length_min=params.geometry.spine_length_min_m,
        spine_length_max=params.geometry.spine_length_max_m,
        active_force_gain=sp.active_force_gain,
        active_tach_gain=sp.active_tachometer_gain_a_s_m,
    )


@njit(cache=True)
def cable_stiffness(c: PlantConstants, cable_length: float) -> float:
    """Ka at a tie-point-to-endpoint length, N/m (``sim.springs``)."""
    return cable_drive_stiffness(cable_length, c.cable_lead, c.cable_ea, c.drive_stiffness)


@njit(cache=True)
def rod_stiffness(c: PlantConstants, spine_length: float) -> float:
    """Kr at spine length R, N·m/rad (``sim.springs``)."""
    return rod_bending_stiffness(
        spine_length, c.cylinder_top, c.rod_length, c.rod_tip_offset, c.rod_ei, c.cylinder_ei
    )


@njit(cache=True)
def _endpoint_and_cables(
    c: PlantConstants, q: FloatArray, lengths: FloatArray, jac: FloatArray
) -> None:
    """Fill ``lengths`` (3,) with Lie and ``jac`` (3, 3) with ∂Lie/∂(R, θ1e, θ2e)."""
    r, t1, t2 = q[I_R], q[I_TH1E], q[I_TH2E]
    s1, c1, s2, c2 = math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2)
    x, y, z = r * s1 * s2, -r * c2, r * c1 * s2
    dx = (s1 * s2, r * c1 * s2, r * s1 * c2)  # ∂x/∂(R, θ1e, θ2e), eq 3.4 (corrected)
    dy = (-c2, 0.0, r * s2)
    dz = (c1 * s2, -r * s1 * s2, r * c1 * c2)
    rb = c.base_radius
    h = 0.5 * math.sqrt(3.0) * rb
    ties = ((rb, 0.0), (-0.5 * rb, -h), (-0.5 * rb, h))
    for i in range(3):
        ex, ey = x - ties[i][0], y - ties[i][1]
        length = math.sqrt(ex * ex + ey * ey + z * z)
        lengths[i] = length
        for k in range(3):
            jac[i, k] = (ex * dx[k] + ey * dy[k] + z * dz[k]) / length


@njit(cache=True)
def smooth_dynamics(
    c: PlantConstants,
    q: FloatArray,
    v: FloatArray,
    gravity_on: bool,
    spine_cable_on: bool,
    mass: FloatArray,
    force: FloatArray,
    tension: FloatArray,
) -> float:
    """The mass matrix diagonal and the generalized forces other than drives and friction.

    Fills ``mass`` (9,) with M_kk, ``force`` (9,) with −∂U/∂q + the velocity terms of T + the
    structural damping, and ``tension`` (3,) with the cable tensions (N, ≥ 0); returns the
    spine drive cable's tension (N, ≥ 0). With ``spine_cable_on`` False the spine cable is
    disconnected (passive spine).
    """
    r = q[I_R]
    s2e, c2e = math.sin(q[I_TH2E]), math.cos(q[I_TH2E])
    s1e, c1e = math.sin(q[I_TH1E]), math.cos(q[I_TH1E])
    s1, c1 = math.sin(q[I_TH1]), math.cos(q[I_TH1])
    s2, c2 = math.sin(q[I_TH2]), math.cos(q[I_TH2])
    me = c.endpoint_mass
    lc2 = r - c.rod_cg_offset
    jt = c.transverse_inertia_fixed + c.rod_rest_mass * lc2 * lc2
    djt = 2.0 * c.rod_rest_mass * lc2  # dJt/dR
    ja = c.axial_inertia

    for k in range(3):
        mass[k] = c.drum_mass
    mass[I_R] = c.radial_mass
    mass[I_TH1E] = me * r * r * s2e * s2e
    mass[I_TH2E] = me * r * r
    mass[I_TH1] = jt * s2 * s2 + ja * c2 * c2
    mass[I_TH2] = jt
    mass[I_S] = c.spine_drum_mass

    for k in range(N_COORDINATES):
        force[k] = 0.0
    vr, v1e, v2e, v1, v2 = v[I_R], v[I_TH1E], v[I_TH2E], v[I_TH1], v[I_TH2]
    # Velocity terms: −Σ_j ∂M_kk/∂q_j q̇_j q̇_k + ½ Σ_j ∂M_jj/∂q_k q̇_j²
    force[I_R] += me * r * s2e * s2e * v1e * v1e + me * r * v2e * v2e
    force[I_R] += 0.5 * djt * (s2 * s2 * v1 * v1 + v2 * v2)
    force[I_TH1E] -= (2.0 * me * r * s2e * s2e * vr + 2.0 * me * r * r * s2e * c2e * v2e) * v1e
    force[I_TH2E] += -2.0 * me * r * vr * v2e + me * r * r * s2e * c2e * v1e * v1e
    force[I_TH1] -= (djt * s2 * s2 * vr + 2.0 * (jt - ja) * s2 * c2 * v2) * v1
    force[I_TH2] += -djt * vr * v2 + (jt - ja) * s2 * c2 * v1 * v1

    # Cables: U = ½ Ka(Le) (Le − L)²₊ with Ka' = −Ka²/EA; damping on the stretch rate.
    lengths = np.empty(3)
    jac = np.empty((3, 3))
    _endpoint_and_cables(c, q, lengths, jac)
    for i in range(3):
        stretch = lengths[i] - q[i]
        if stretch <= 0.0:
            tension[i] = 0.0
            continue
        ka = cable_stiffness(c, lengths[i])
        rate = jac[i, 0] * vr + jac[i, 1] * v1e + jac[i, 2] * v2e - v[i]
        elastic_on_drum = ka * stretch
        elastic_on_end = ka * stretch - 0.5 * ka * ka / c.cable_ea * stretch * stretch
        damping = c.cable_damping_time * ka * rate
        pull_drum = max(elastic_on_drum + damping, 0.0)
        pull_end = max(elastic_on_end + damping, 0.0)
        tension[i] = pull_drum
        force[i] += pull_drum
        force[I_R] -= pull_end * jac[i, 0]
        force[I_TH1E] -= pull_end * jac[i, 1]
        force[I_TH2E] -= pull_end * jac[i, 2]

    # Rod bending: U = ½ Kr(R) Δ², Kr' by central difference (it is smooth in R).
    kr = rod_stiffness(c, r)
    dkr = (rod_stiffness(c, r + 1e-6) - rod_stiffness(c, r - 1e-6)) / 2e-6
    d1, d2 = q[I_TH1E] - q[I_TH1], q[I_TH2E] - q[I_TH2]
    br = c.rod_damping_time * kr
    m1 = kr * d1 + br * (v1e - v1)
    m2 = kr * d2 + br * (v2e - v2)
    force[I_TH1E] -= m1
    force[I_TH1] += m1
    force[I_TH2E] -= m2
    force[I_TH2] += m2
    force[I_R] -= 0.5 * dkr * (d1 * d1 + d2 * d2)

    # Spine drive cable: U = ½ ks (S − R)²₊
    spine_tension = 0.0
    if spine_cable_on:
        stretch = q[I_S] - r
        if stretch > 0.0:
            spine_tension = c.spine_cable_stiffness * stretch
            force[I_S] -= spine_tension
            force[I_R] += spine_tension

    if gravity_on:
        g = c.gravity
        w = c.base_gravity_moment_fixed + c.rod_rest_mass * lc2
        force[I_R] -= g * (c.rod_rest_mass * c1 * s2 + me * c1e * s2e)
        force[I_TH1] += g * w * s1 * s2
        force[I_TH2] -= g * w * c1 * c2
        force[I_TH1E] += g * me * r * s1e * s2e
        force[I_TH2E] -= g * me * r * c1e * c2e
    return spine_tension


@njit(cache=True)
def energy(
    c: PlantConstants, q: FloatArray, v: FloatArray, gravity_on: bool, spine_cable_on: bool
) -> float:
    """Total mechanical energy T + U, J (the energy the equations of motion conserve)."""
    mass = np.empty(N_COORDINATES)
    force = np.empty(N_COORDINATES)
    tension = np.empty(3)
    smooth_dynamics(c, q, v, gravity_on, spine_cable_on, mass, force, tension)
    kinetic = 0.0
    for k in range(N_COORDINATES):
        kinetic += 0.5 * mass[k] * v[k] * v[k]
    lengths = np.empty(3)
    jac = np.empty((3, 3))
    _endpoint_and_cables(c, q, lengths, jac)
    potential = 0.0
    for i in range(3):
        stretch = lengths[i] - q[i]
        if stretch > 0.0:
            potential += 0.5 * cable_stiffness(c, lengths[i]) * stretch * stretch
    r = q[I_R]
    kr = rod_stiffness(c, r)
    potential += 0.5 * kr * ((q[I_TH1E] - q[I_TH1]) ** 2 + (q[I_TH2E] - q[I_TH2]) ** 2)
    if spine_cable_on and q[I_S] > r:
        potential += 0.5 * c.spine_cable_stiffness * (q[I_S] - r) ** 2
    if gravity_on:
        w = c.base_gravity_moment_fixed + c.rod_rest_mass * (r - c.rod_cg_offset)
        potential += c.gravity * w * math.cos(q[I_TH1]) * math.sin(q[I_TH2])
        potential += c.gravity * c.endpoint_mass * r * math.cos(q[I_TH1E]) * math.sin(q[I_TH2E])
    return float(kinetic + potential)
