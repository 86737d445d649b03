"""Statics: cable tensions from the spine force and the loads (thesis chapter 4).

Sign conventions. Here a cable tension is **positive when the cable pulls** the endpoint toward
its tie point. The thesis' T_L is positive for compression (eq 4.1: "positive for compression
which corresponds to increasing cable length"), so ``T_L = −cable_tension_n``. The thesis' F_e is
the force the manipulator exerts on the environment; the API takes ``external_force_n``, the force
the environment applies to the endpoint, so ``F_e = −external_force_n``. The spine force F_s
pushes the endpoint outward along the spine (eq 4.4: ``F_s = F_s·u`` with u = x_e/R).

With J_xe = ∂L/∂x_e (whose rows are the unit vectors from the tie points to the endpoint), the
equilibrium of eq 4.2, ``J_xeᵀ T_L + F_s = F_e``, reads in these conventions

    J_xeᵀ t = F_s·u + f_env + f_g,                                          (eq 4.2/4.3)

where f_g is the endpoint-equivalent force of gravity: the generalized gravity forces of the
spine (Appendix 9.1 G), the counterweight and the load, mapped to the endpoint by virtual work,
f_g = −∇U(x_e). The thesis allows gravity to be added "to either the external forces or the
spine force" (chapter 4); here it is kept apart so each part can be switched off.

A returned tension can be negative: it is the tension equilibrium would need, and a negative
value means that cable would have to push (it goes slack and the robot collapses). ``taut`` says
whether all three are non-negative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim.kinematics import FloatArray, jacobian_endpoint_to_cable
from sim.params import RobotParams

__all__ = [
    "LoadCase",
    "StaticsResult",
    "cable_tensions",
    "generalized_gravity",
    "gravity_endpoint_force",
    "gravity_potential",
    "max_load",
    "min_spine_force",
    "solve_statics",
]

_TAUT_TOLERANCE = 1e-9
"""Relative rounding allowance when calling a cable taut at exactly zero tension."""


@dataclass(frozen=True, kw_only=True)
class LoadCase:
    """What loads the endpoint besides the spine force, and which gravity terms are on."""

    load_mass_kg: float = 0.0
    """Mass carried at the endpoint."""
    external_force_n: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Force the environment applies to the endpoint, base frame."""
    spine_gravity: bool = True
    """Weight of the rod and cylinder."""
    load_gravity: bool = True
    """Weight of the load mass."""
    counterbalance: bool = True
    """Weight of the counterweight (False: the counterweight is removed)."""

    @classmethod
    def robot(cls, *, load_mass_kg: float = 0.0, gravity: bool = True) -> LoadCase:
        """The robot as an operator sets it: a load at the endpoint, and gravity on spine, load
        and counterweight together (on the bench) or on none of them (the space case)."""
        if not gravity:
            return cls.weightless(load_mass_kg=load_mass_kg)
        return cls(load_mass_kg=load_mass_kg)

    @classmethod
    def weightless(cls, *, load_mass_kg: float = 0.0) -> LoadCase:
        """The same robot with every gravity term off (the space case of chapter 4, item 6)."""
        return cls(
            load_mass_kg=load_mass_kg, spine_gravity=False, load_gravity=False, counterbalance=False
        )


def _potential_coefficients(
    params: RobotParams, case: LoadCase
) -> tuple[float, float, float, float]:
    """(g, A, B, m) such that U = g·z·(A + m + B/R).

    A = Mr and B = Mp·Lc1 − Mr·a − Mcw·d (a = rod tip offset + half the rod) come from the
    moments of the spine parts about the pivot, Mr·(R − a) + Mp·Lc1 − Mcw·d = A·R + B; m is the
    load mass. Each term is zero when its switch in ``case`` is off.
    """
    m = params.masses
    g = params.environment.gravity_m_s2
    rod_offset = m.rod_tip_to_endpoint_m + 0.5 * m.rod_length_m
    a = 0.0
    b = 0.0
    if case.spine_gravity:
        a += m.rod_mass_kg
        b += m.cylinder_mass_kg * m.cylinder_cg_m - m.rod_mass_kg * rod_offset
    if case.counterbalance:
        b -= m.counterweight_mass_kg * m.counterweight_offset_m
    load = case.load_mass_kg if case.load_gravity else 0.0
    return g, a, b, load


def gravity_potential(params: RobotParams, endpoint: npt.ArrayLike, case: LoadCase) -> FloatArray:
    """Gravitational potential energy U of spine, counterweight and load, J (zero at z = 0).

    Every mass lies on the spine axis, so its height is its distance from the pivot times
    z/R: U = g·z·(Mr·(R − a) + Mp·Lc1 − Mcw·d)/R + m_load·g·z (chapter 9, eq 9.4's moments).
    """
    x = np.asarray(endpoint, dtype=float)
    g, a, b, load = _potential_coefficients(params, case)
    r = np.linalg.norm(x, axis=-1)
    result: FloatArray = g * x[..., 2] * (a + load + b / r)
    return result


def gravity_endpoint_force(
    params: RobotParams, endpoint: npt.ArrayLike, case: LoadCase
) -> FloatArray:
    """Endpoint-equivalent force of gravity f_g = −∇U(x_e), N (base frame).

    Applied at the endpoint it does the same virtual work as gravity on the spine parts, the
    counterweight and the load. With U = g·z·f(R), f = A + B/R: ∇U = g·(f·ẑ − z·B/R³·x_e).
    """
    x = np.asarray(endpoint, dtype=float)
    g, a, b, load = _potential_coefficients(params, case)
    r = np.linalg.norm(x, axis=-1, keepdims=True)
    z = x[..., 2:3]
    up = np.zeros_like(x)
    up[..., 2] = 1.0
    result: FloatArray = -g * ((a + load + b / r) * up - z * b / r**3 * x)
    return result


def generalized_gravity(params: RobotParams, joint: npt.ArrayLike, case: LoadCase) -> FloatArray:
    """Generalized gravity forces ∂U/∂q in joint order (R, θ1, θ2): N, N·m, N·m.

    Appendix 9.1's G (ordered there θ1, θ2, R), with the counterweight lumped into Mp·Lc1 as
    that appendix does and the load added at the endpoint (Lc = R):
    G_θ1 = −(Mp Lc1 + Mr Lc2 + m R) g sinθ1 sinθ2, G_θ2 = (Mp Lc1 + Mr Lc2 + m R) g cosθ1 cosθ2,
    G_R = (Mr + m) g cosθ1 sinθ2.
    """
    q = np.asarray(joint, dtype=float)
    r, t1, t2 = q[..., 0], q[..., 1], q[..., 2]
    g, a, b, load = _potential_coefficients(params, case)
    moment = (a + load) * r + b  # Mp Lc1 + Mr Lc2 − Mcw d + m R
    return np.stack(
        [
            (a + load) * g * np.cos(t1) * np.sin(t2),
            -moment * g * np.sin(t1) * np.sin(t2),
            moment * g * np.cos(t1) * np.cos(t2),
        ],
        axis=-1,
    )


def _solve_transposed(jac: FloatArray, rhs: FloatArray) -> FloatArray:
    """Solve J_xeᵀ t = rhs for t over leading axes."""
    solved = np.linalg.solve(np.swapaxes(jac, -1, -2), rhs[..., np.newaxis])
    return np.asarray(solved[..., 0], dtype=np.float64)


def _spine_direction(x: FloatArray) -> FloatArray:
    result: FloatArray = x / np.linalg.norm(x, axis=-1, keepdims=True)
    return result


def _load_force(params: RobotParams, case: LoadCase) -> FloatArray:
    """The load on the endpoint: the environment's force plus the load mass' weight, N."""
    force = np.array(case.external_force_n, dtype=float)
    if case.load_gravity:
        force[2] -= case.load_mass_kg * params.environment.gravity_m_s2
    return force


def _tension_parts(
    params: RobotParams, endpoint: FloatArray, case: LoadCase
) -> tuple[FloatArray, FloatArray]:
    """(t per newton of spine force, t at zero spine force): t = F_s·t_u + t_0."""
    jac = jacobian_endpoint_to_cable(endpoint, params.geometry.base_radius_m)
    loads = gravity_endpoint_force(params, endpoint, case) + np.asarray(case.external_force_n)
    per_spine_newton = _solve_transposed(jac, _spine_direction(endpoint))
    at_zero_spine_force = _solve_transposed(jac, loads)
    return per_spine_newton, at_zero_spine_force


def cable_tensions(
    params: RobotParams, endpoint: npt.ArrayLike, spine_force_n: npt.ArrayLike, case: LoadCase
) -> FloatArray:
    """Cable tensions (positive pulling) in equilibrium, eq 4.2/4.3; N, last axis (t1, t2, t3)."""
    x = np.asarray(endpoint, dtype=float)
    per_spine_newton, at_zero = _tension_parts(params, x, case)
    force = np.asarray(spine_force_n, dtype=float)[..., np.newaxis]
    result: FloatArray = force * per_spine_newton + at_zero
    return result


def min_spine_force(params: RobotParams, endpoint: npt.ArrayLike, case: LoadCase) -> FloatArray:
    """The smallest spine force that keeps every cable taut, eq 4.5; N.

    Each cable i goes slack at F_si = −t_0,i / t_u,i; the minimum for rigidity is the largest.
    The spine can only push, so the result is never below 0. It is ``inf`` where a cable that
    the loads slacken cannot be tensioned by the spine at all (t_u,i ≤ 0).
    """
    x = np.asarray(endpoint, dtype=float)
    per_spine_newton, at_zero = _tension_parts(params, x, case)
    pulls = per_spine_newton > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        slack_force = np.where(pulls, -at_zero / per_spine_newton, -np.inf)
    hopeless = np.any(~pulls & (at_zero < 0.0), axis=-1)
    result: FloatArray = np.where(hopeless, np.inf, np.maximum(slack_force.max(axis=-1), 0.0))
    return result


def max_load(
    params: RobotParams, endpoint: npt.ArrayLike, spine_force_n: npt.ArrayLike, case: LoadCase
) -> FloatArray:
    """The largest load the given spine force holds with every cable taut, eq 4.6; N.

    The load is ``case``'s load (load mass weight plus environment force), scaled along its
    own direction — straight down when it is zero. The spine's and counterweight's gravity stay
    with the spine force, as chapter 4 allows. Loads from 0 upward that keep every cable taut
    form an interval; this returns its upper end — the load at which the first cable goes slack
    — ``inf`` if no cable ever does, and 0 if no load at all keeps every cable taut.
    """
    x = np.asarray(endpoint, dtype=float)
    jac = jacobian_endpoint_to_cable(x, params.geometry.base_radius_m)
    load = _load_force(params, case)
    magnitude = float(np.linalg.norm(load))
    direction = load / magnitude if magnitude > 0.0 else np.array([0.0, 0.0, -1.0])
    without_load = LoadCase(
        spine_gravity=case.spine_gravity, load_gravity=False, counterbalance=case.counterbalance
    )
    base = cable_tensions(params, x, spine_force_n, without_load)
    per_load_newton = _solve_transposed(jac, np.broadcast_to(direction, x.shape))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = base / -per_load_newton  # load at which cable i crosses zero tension
    upper = np.where(per_load_newton < 0.0, ratio, np.inf).min(axis=-1)
    lower = np.where(per_load_newton > 0.0, ratio, -np.inf).max(axis=-1)
    never = np.any((per_load_newton == 0.0) & (base < 0.0), axis=-1)
    feasible = (upper >= np.maximum(lower, 0.0)) & ~never
    result: FloatArray = np.where(feasible, upper, 0.0)
    return result


@dataclass(frozen=True, kw_only=True)
class StaticsResult:
    """The statics of one pose."""

    cable_tension_n: tuple[float, float, float]
    """Equilibrium tensions, positive pulling (negative: that cable would have to push)."""
    spine_force_n: float
    """The spine force the tensions are for."""
    min_spine_force_n: float
    """Eq 4.5: the smallest spine force keeping every cable taut (inf: none does)."""
    max_load_n: float
    """Eq 4.6: the largest load along the load's direction at this spine force (inf: no limit)."""
    taut: bool
    """Whether every cable is in tension."""


def solve_statics(
    params: RobotParams,
    endpoint: npt.ArrayLike,
    case: LoadCase,
    *,
    spine_force_n: float | None = None,
) -> StaticsResult:
    """Tensions, minimum spine force and maximum load at one endpoint position.

    With ``spine_force_n`` omitted the minimum spine force (eq 4.5) is used.
    """
    x = np.asarray(endpoint, dtype=float)
    fs_min = float(min_spine_force(params, x, case))
    force = fs_min if spine_force_n is None else float(spine_force_n)
    tensions = cable_tensions(params, x, force, case)
    scale = 1.0 + float(np.max(np.abs(tensions)))
    return StaticsResult(
        cable_tension_n=(float(tensions[0]), float(tensions[1]), float(tensions[2])),
        spine_force_n=force,
        min_spine_force_n=fs_min,
        max_load_n=float(max_load(params, x, force, case)),
        taut=bool(np.all(tensions >= -_TAUT_TOLERANCE * scale)),
    )
