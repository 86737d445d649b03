"""The nonlinear rigid-spine equations (chapter 9, eq 9.3, Appendix 9.1).

H(q) q̈ + h(q, q̇) + G(q) = Q with q = (θ1, θ2, R) in Appendix 9.1's order and Q the generalized
forces (Γθ1, Γθ2, Fr) — the cables are not in this model. Derived from
T = ½ (J sin²θ2 + Ja cos²θ2) θ̇1² + ½ J θ̇2² + ½ m Ṙ² with J(R) = Mp Lc1² + Mr Lc2(R)² + Iprx
(+ m_load R² with a load), Ja the axial inertia, m = Mr + m_load, and U = g W(R) cosθ1 sinθ2.

Corrections to the printed Appendix 9.1 (both from Lagrange's equations, checked by energy
conservation in the tests): h(2,1)'s first term is −(J − Ja) sinθ2 cosθ2 θ̇1² — printed with
sinθ1 for sinθ2 and θ1² for θ̇1².
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim.kinematics import FloatArray
from sim.params import RobotParams

__all__ = ["RigidSpineTerms", "rigid_spine_energy", "rigid_spine_terms"]


@dataclass(frozen=True, kw_only=True)
class RigidSpineTerms:
    """Eq 9.3's terms at one state, Appendix 9.1 order (θ1, θ2, R)."""

    inertia: FloatArray
    """Diagonal of H (H is diagonal: ch 9)."""
    velocity: FloatArray
    """h(q, q̇): Coriolis and centrifugal terms."""
    gravity: FloatArray
    """G(q)."""


def _spine(params: RobotParams, r: float, load_kg: float) -> tuple[float, float, float, float]:
    """(J, dJ/dR, W·g-free moment Σm·d, axial inertia) of the rigid spine at length R."""
    m = params.masses
    lc2 = m.rod_cg_m(r)
    cylinder = m.cylinder_mass_kg * (m.cylinder_length_m**2 / 12.0 + m.cylinder_cg_m**2)
    counterweight = m.counterweight_mass_kg * m.counterweight_offset_m**2
    rod = m.rod_mass_kg * (m.rod_length_m**2 / 12.0 + lc2**2)
    j = cylinder + counterweight + rod + load_kg * r**2
    dj = 2.0 * m.rod_mass_kg * lc2 + 2.0 * load_kg * r
    moment = (
        m.cylinder_mass_kg * m.cylinder_cg_m
        - m.counterweight_mass_kg * m.counterweight_offset_m
        + m.rod_mass_kg * lc2
        + load_kg * r
    )
    axial = m.cylinder_mass_kg * (0.5 * 1.125 * 0.0254) ** 2
    return j, dj, moment, axial


def rigid_spine_terms(
    params: RobotParams,
    joint: npt.ArrayLike,
    rates: npt.ArrayLike,
    *,
    load_kg: float = 0.0,
    gravity: bool = True,
) -> RigidSpineTerms:
    """H, h and G of eq 9.3 at q = (θ1, θ2, R), q̇ = (θ̇1, θ̇2, Ṙ)."""
    t1, t2, r = (float(v) for v in np.asarray(joint, dtype=float))
    w1, w2, vr = (float(v) for v in np.asarray(rates, dtype=float))
    j, dj, moment, ja = _spine(params, r, load_kg)
    s1, c1, s2, c2 = math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2)
    g = params.environment.gravity_m_s2 if gravity else 0.0
    mass = params.masses.rod_mass_kg + load_kg
    inertia = np.array([j * s2 * s2 + ja * c2 * c2, j, mass])
    velocity = np.array(
        [
            dj * s2 * s2 * vr * w1 + 2.0 * (j - ja) * s2 * c2 * w1 * w2,
            -(j - ja) * s2 * c2 * w1 * w1 + dj * vr * w2,
            -0.5 * dj * (s2 * s2 * w1 * w1 + w2 * w2),
        ]
    )
    # U = g·(Σ m·d)·cosθ1 sinθ2; Σ m·d grows with R by the rod's and the load's mass
    gravity_terms = np.array([-moment * g * s1 * s2, moment * g * c1 * c2, mass * g * c1 * s2])
    return RigidSpineTerms(inertia=inertia, velocity=velocity, gravity=gravity_terms)


def rigid_spine_energy(
    params: RobotParams,
    joint: npt.ArrayLike,
    rates: npt.ArrayLike,
    *,
    load_kg: float = 0.0,
    gravity: bool = True,
) -> float:
    """T + U of the rigid spine, J."""
    t1, t2, r = (float(v) for v in np.asarray(joint, dtype=float))
    w = np.asarray(rates, dtype=float)
    terms = rigid_spine_terms(params, joint, rates, load_kg=load_kg, gravity=gravity)
    kinetic = 0.5 * float(np.sum(terms.inertia * w * w))
    _, _, moment, _ = _spine(params, r, load_kg)
    g = params.environment.gravity_m_s2 if gravity else 0.0
    return kinetic + g * moment * math.cos(t1) * math.sin(t2)
