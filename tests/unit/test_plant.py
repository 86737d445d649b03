"""The nonlinear flexible plant (``sim.plant``, ``sim.drives``; thesis Appendices 9.2–9.3).

Each test checks the plant against something computed independently of its equations: the
energy the equations of motion must conserve, the linear model of Appendix 9.3, the interpreted
run of the same kernel, a four-times-finer physics step and the one-sided cable law.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sim.flexible import cable_drive_stiffness, linear_model
from sim.kinematics import FloatArray, cable_lengths, endpoint_from_joint
from sim.params import RobotParams
from sim.plant import N_COORDINATES, PlantConstants, energy, plant_constants, smooth_dynamics
from sim.robot import RobotSettings, SimulatedRobot
from sim.statics import LoadCase, solve_statics
from sim.step_response import CABLE_STEP_M, step_response

REPO_ROOT = Path(__file__).resolve().parents[2]


def _undamped(params: RobotParams) -> RobotParams:
    """``params`` without the structural damping of eq 9.12 (a conservative plant)."""
    structure = dataclasses.replace(
        params.structure, cable_damping_time_s=0.0, rod_damping_time_s=0.0
    )
    return dataclasses.replace(params, structure=structure)


def _dynamics(
    c: PlantConstants, q: FloatArray, v: FloatArray, *, gravity: bool, spine_cable: bool
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(mass diagonal, generalized force, cable tensions) from ``smooth_dynamics``."""
    mass = np.empty(N_COORDINATES)
    force = np.empty(N_COORDINATES)
    tension = np.empty(3)
    smooth_dynamics(c, q, v, gravity, spine_cable, mass, force, tension)
    return mass, force, tension


# ------------------------------------------------------------------------------ energy


ENERGY_CASES = [
    # (gravity, spine cable, duration). Without a spine force nothing holds the rod up against
    # gravity (cables only pull it toward the base), so with gravity on and the spine cable off
    # the rod falls freely at ≈ g: 0.3 s keeps it above the cylinder top, inside the region
    # where Kr(R) is smooth. With the spine cable on, the 7 kg spine drum carries the rod and
    # the pair sinks at only ≈ 0.8 m/s², so 1 s is fine.
    pytest.param(False, False, 1.0, id="no-gravity"),
    pytest.param(True, False, 0.3, id="gravity"),
    pytest.param(False, True, 1.0, id="no-gravity-spine-cable"),
    pytest.param(True, True, 1.0, id="gravity-spine-cable"),
]


@pytest.mark.parametrize(("gravity", "spine_cable", "duration_s"), ENERGY_CASES)
def test_equations_of_motion_conserve_energy(
    params: RobotParams, gravity: bool, spine_cable: bool, duration_s: float
) -> None:
    """Without damping, drives and friction, M q̈ = Q(q, q̇) must conserve T + U.

    ``smooth_dynamics`` derives Q from the energies by hand (−∂U/∂q plus Lagrange's velocity
    terms); ``energy`` evaluates T + U directly. Along a solution dE/dt = Σ q̇k·(Qk + ∂U/∂qk
    − Σj ∂Mkk/∂qj q̇j q̇k + ½ Σj ∂Mjj/∂qk q̇j²), zero only when Q has exactly Lagrange's
    terms, so a wrong sign or factor in any gradient or velocity term shows as drift.
    The start is off every symmetry: spine tilted 0.1 rad, the rod bent (θ1e − θ1 = 4 mrad,
    θ2e − θ2 = −3 mrad), every coordinate moving, and the drums paid out 0.2 mm short of the
    geometric cable lengths so the cables start taut (≈ 1.6 N) and then slacken and re-tighten
    as the drums and the rod exchange momentum. With the spine cable on, S starts 0.1 mm past
    R (≈ 6 N).

    Tolerance: |E(t) − E(0)| ≤ 1e-6 of the largest kinetic energy of the run (the energy that
    actually changes form; E itself has an arbitrary gravity offset). DOP853 at rtol 1e-10
    keeps the drift near 1e-9 of that; the kinks of the one-sided cable law (force C⁰, energy
    C¹) cost the integrator steps, not accuracy.
    """
    c = plant_constants(_undamped(params), 0.0)
    r, theta1, theta2 = 1.7, 0.1, 0.5 * math.pi
    theta1e, theta2e = theta1 + 0.004, theta2 - 0.003
    q0 = np.zeros(N_COORDINATES)
    geometric = cable_lengths(endpoint_from_joint([r, theta1e, theta2e]), c.base_radius)
    q0[:3] = geometric - 2e-4
    q0[3:8] = [r, theta1e, theta2e, theta1, theta2]
    q0[8] = r + (1e-4 if spine_cable else 0.0)
    v0 = np.array([0.01, -0.005, 0.002, 0.02, 0.3, -0.2, -0.1, 0.15, 0.0])
    v0[8] = v0[3]

    def rhs(_t: float, y: FloatArray) -> FloatArray:
        mass, force, _ = _dynamics(c, y[:9], y[9:], gravity=gravity, spine_cable=spine_cable)
        return np.concatenate([y[9:], force / mass])

    times = np.linspace(0.0, duration_s, 401)
    solution = solve_ivp(
        rhs,
        (0.0, duration_s),
        np.concatenate([q0, v0]),
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        t_eval=times,
    )
    assert solution.success, solution.message
    energies = []
    kinetic = []
    for k in range(times.size):
        q, v = solution.y[:9, k].copy(), solution.y[9:, k].copy()
        energies.append(float(energy(c, q, v, gravity, spine_cable)))
        mass, _, _ = _dynamics(c, q, v, gravity=gravity, spine_cable=spine_cable)
        kinetic.append(0.5 * float(mass @ v**2))
    spine = solution.y[3]
    # the run stayed where Kr(R) is smooth: rod out of the cylinder, and still inside it
    assert spine.min() > c.cylinder_top + 0.05
    assert spine.max() < c.rod_length + c.rod_tip_offset + c.cylinder_top - 0.05
    drift = np.abs(np.array(energies) - energies[0])
    assert drift.max() <= 1e-6 * max(kinetic)


# ------------------------------------------------------------------------------ linearization


def test_linearization_at_the_vertical_is_appendix_9_3(params: RobotParams) -> None:
    """At the vertical (θ1 = θ1e = 0, θ2 = θ2e = π/2, R = 1.778 m), −∂Q/∂q of the nonlinear
    plant is Appendix 9.3's stiffness matrix and its mass diagonal is Appendix 9.3's.

    Gravity, spine cable and damping off, so the only forces are the cables and the rod. The
    cables are stretched 0.1 mm (a cable only pulls; at zero stretch the central difference
    would straddle the kink). That preload t = Ka·0.1 mm ≈ 0.8 N adds what the linear model
    leaves out: the geometric stiffness t/L per cable, times up to R² in the angle
    coordinates, and the change of Ka with length, 2·Ka·(Ka/EA)·stretch per cable. Their sum
    over the three cables, bounded by 3·(t/L + 2·Ka²/EA·stretch)·max(1, R²) ≈ 10 N/m, is
    ≈ 4e-4 of the largest entry (3·Ka·R²/L² ≈ 2.3e4 N/m); the tolerance, 1e-3 of that entry,
    sits above it and far below any real term (the smallest, the rod's Kr ≈ 450 N·m/rad, is
    2% of it). The rod rows and columns (θ1, θ2) see no cable and no preload, so there the
    match is to 1e-6 of Kr, the central difference's rounding (step 1e-7).

    Ka(L) and Kr(R) themselves are one definition shared by both (``sim.springs``); what this
    checks is the plant's assembly of them: the cable Jacobians, the signs and couplings of
    every force, and the masses.
    """
    p = _undamped(params)
    c = plant_constants(p, 0.0)
    r, stretch = 1.778, 1e-4
    q0 = np.zeros(N_COORDINATES)
    q0[3:8] = [r, 0.0, 0.5 * math.pi, 0.0, 0.5 * math.pi]
    lengths = cable_lengths(endpoint_from_joint([r, 0.0, 0.5 * math.pi]), c.base_radius)
    q0[:3] = lengths - stretch
    q0[8] = r
    zero = np.zeros(N_COORDINATES)

    step = 1e-7
    numeric = np.zeros((8, 8))
    for j in range(8):
        dq = np.zeros(N_COORDINATES)
        dq[j] = step
        _, plus, _ = _dynamics(c, q0 + dq, zero, gravity=False, spine_cable=False)
        _, minus, _ = _dynamics(c, q0 - dq, zero, gravity=False, spine_cable=False)
        numeric[:, j] = -(plus[:8] - minus[:8]) / (2.0 * step)

    model = linear_model(p, r)
    largest = float(np.abs(model.stiffness).max())
    length = float(lengths[0])
    ka = float(cable_drive_stiffness(p, length))
    tension = ka * stretch
    preload = 3.0 * (tension / length + 2.0 * ka * ka / c.cable_ea * stretch) * max(1.0, r * r)
    assert preload < 0.5e-3 * largest  # the tolerance below covers the neglected preload terms
    np.testing.assert_allclose(numeric, model.stiffness, rtol=0.0, atol=1e-3 * largest)
    kr = model.rod_stiffness_n_m_rad
    np.testing.assert_allclose(numeric[6:, :], model.stiffness[6:, :], rtol=0.0, atol=1e-6 * kr)
    np.testing.assert_allclose(numeric[:, 6:], model.stiffness[:, 6:], rtol=0.0, atol=1e-6 * kr)

    mass, _, tensions = _dynamics(c, q0, zero, gravity=False, spine_cable=False)
    np.testing.assert_allclose(tensions, tension, rtol=1e-9)
    np.testing.assert_allclose(mass[:8], np.diag(model.mass), rtol=1e-12)


# ------------------------------------------------------------------------------ compiled kernel


def kernel_scenario() -> dict[str, Any]:
    """A short run with every part of the kernel busy: the active spine's force loop winding
    its cable in, the cable loops and friction breaking away on an off-axis setpoint change.
    Imported by the subprocess of ``test_compiled_kernel_equals_interpreted_reference``."""
    robot = SimulatedRobot(
        endpoint_m=[0.0, 0.0, 1.778], settings=RobotSettings(spine_mode="active")
    )
    robot.step(0.02)
    robot.set_endpoint_setpoint([0.03, -0.02, 1.77])
    robot.step(0.1)
    return {
        "q": robot._state.q.tolist(),
        "v": robot._state.v.tolist(),
        "cable_tension_n": robot.sample()["cable_tension_n"],
        "spine_force_n": robot.sample()["spine_force_n"],
    }


_CHILD = """
import json
import numba
from sim.plant import smooth_dynamics
from tests.unit.test_plant import kernel_scenario
result = kernel_scenario()
result["jit_disabled"] = bool(numba.config.DISABLE_JIT)
result["compiled"] = hasattr(smooth_dynamics, "py_func")
print(json.dumps(result))
"""


def test_compiled_kernel_equals_interpreted_reference() -> None:
    """The numba-compiled plant and drives give the same state as the very same Python code
    run interpreted (``NUMBA_DISABLE_JIT=1``, the reference ``sim.plant`` names).

    This catches what compilation can change: integer/float typing of a constant, a branch
    numba types differently, a NamedTuple field read wrongly. Both runs do the same IEEE
    operations in the same order, so they agree to rounding (in practice bit for bit); 1e-9
    relative (of each vector's largest entry) leaves room for a libm difference in sin/cos
    amplified over the 0.12 s, while a term computed differently shows far above it.
    """
    here = kernel_scenario()
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    child = subprocess.run(
        [sys.executable, "-c", _CHILD],
        cwd=REPO_ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert child.returncode == 0, child.stderr
    there = json.loads(child.stdout.strip().splitlines()[-1])
    assert there["jit_disabled"] is True
    assert there["compiled"] is False  # the child really ran the Python functions
    from sim.plant import smooth_dynamics as compiled

    assert hasattr(compiled, "py_func")  # and this process the compiled ones
    for key in ("q", "v", "cable_tension_n"):
        a, b = np.array(here[key]), np.array(there[key])
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-9 * float(np.abs(b).max()))
    assert here["spine_force_n"] == pytest.approx(there["spine_force_n"], rel=1e-9)


# ------------------------------------------------------------------------------ physics step


def _x_step_theta1e(params: RobotParams, physics_step_s: float) -> FloatArray:
    """θ1e over 1 s of the Xe step of ``sim.step_response`` at R = 1.778 m, sampled every
    control period, with the given physics step (the same commands, step by step)."""
    r, rb = 1.778, params.geometry.base_radius_m
    robot = SimulatedRobot(params, endpoint_m=[0.0, 0.0, r], physics_step_s=physics_step_s)
    robot.step(0.5)
    angle = CABLE_STEP_M * math.hypot(r, rb) / (r * rb)
    robot.set_endpoint_setpoint([r * math.sin(angle), 0.0, r * math.cos(angle)])
    series = []
    for _ in range(500):
        robot.step()
        series.append(robot.sample()["theta1e_rad"])
    return np.array(series)


def test_physics_step_is_converged(params: RobotParams) -> None:
    """The 0.5 ms default physics step gives the Xe step response (1 in of cable, ≈ 0.085 rad
    of spine angle at R = 1.778 m) of a 0.125 ms step to within 2% of the step angle.

    ``sim.drives`` argues the step is safe: the fastest oscillatory poles (≈ 300 rad/s) are at
    ω·dt ≈ 0.15, and the drums' stiff tachometer damper is integrated implicitly. If that were
    wrong (an explicit stiff term, a pole past the stability limit) the two runs would differ
    by the whole response or blow up. 2% of the step is what a figure of chapter 7 could
    resolve. The method is first order, so the error should also fall with the step: the
    0.5 ms run's difference from the finest must be 2–4.5 times the 0.25 ms run's (3 for an
    error ∝ dt), which shows the difference is discretization error, not noise of friction.
    The coarse run is checked to be ``step_response``'s own θ1e, so the comparison is of the
    measured step.
    """
    coarse = _x_step_theta1e(params, 5e-4)
    middle = _x_step_theta1e(params, 2.5e-4)
    fine = _x_step_theta1e(params, 1.25e-4)
    measured = step_response(params, axis="x", spine_length_m=1.778, duration_s=1.0)
    np.testing.assert_array_equal(coarse, measured.theta1e_rad)
    angle = (
        CABLE_STEP_M
        * math.hypot(1.778, params.geometry.base_radius_m)
        / (1.778 * params.geometry.base_radius_m)
    )
    assert fine.max() > 0.9 * angle  # the step happened
    coarse_error = float(np.abs(coarse - fine).max())
    middle_error = float(np.abs(middle - fine).max())
    assert coarse_error < 0.02 * angle
    assert 2.0 < coarse_error / middle_error < 4.5


# ------------------------------------------------------------------------------ cable slack


def test_a_cable_paid_out_faster_than_the_spine_can_follow_goes_slack(
    params: RobotParams,
) -> None:
    """A cable only pulls: paid out 5 cm quickly (prefilter at 1000 rad/s), cable 1 goes
    slack; while a cable is slack its tension is exactly 0 (not a small negative push), its
    ``cable_slack`` flag is set and its ``slack:cableN`` warning is present, and no tension is
    ever negative.

    Why not slack at the end of the 1 s: the passive spine keeps pushing, so the endpoint
    swings away from tie point I, about the line through tie points II and III, until
    cable 1 is taut again at its new length (overshooting on the way: cables 2 and 3 go slack
    for a moment at the far end of the swing). That is the right physics: the statics at the
    final pose (spine at its passive force) need a positive tension in cable 1, so no slack
    equilibrium exists there; the test checks that too. With the default 6.2 rad/s prefilter
    the swing keeps up with the drum and cable 1 never goes slack at all.
    """
    robot = SimulatedRobot(
        params, endpoint_m=[0.0, 0.0, 1.778], settings=RobotSettings(prefilter_rad_s=1000.0)
    )
    robot.step()
    lengths = np.array(robot.sample()["cable_length_cmd_m"])
    robot.set_cable_length_setpoint(lengths + np.array([0.05, 0.0, 0.0]))
    samples = []
    for _ in range(500):
        robot.step()
        samples.append(robot.sample())
    tensions = np.array([s["cable_tension_n"] for s in samples])
    slack = np.array([s["cable_slack"] for s in samples])
    warned = np.array([[f"slack:cable{i}" in s["warnings"] for i in (1, 2, 3)] for s in samples])

    assert tensions.min() >= 0.0
    assert slack[10:50, 0].all()  # slack from 20 ms to 100 ms: the drum outran the spine
    np.testing.assert_array_equal(tensions[slack], 0.0)
    assert np.all(tensions[~slack] > 0.0)
    np.testing.assert_array_equal(warned, slack)

    final = samples[-1]
    assert final["endpoint_m"][0] < -0.05  # swung away from tie point I (+x)
    needed = solve_statics(
        params,
        final["endpoint_m"],
        LoadCase(),
        spine_force_n=final["spine_force_n"],
    ).cable_tension_n
    assert needed[0] > 0.0
    assert not final["cable_slack"][0]
