"""Linear analysis of one cable-length loop (chapter 6, eqs 6.2–6.6, figs 6.3, 6.5, 6.6).

The plant from drum force to cable speed is the first-order lag 1/(Meq·s + Beq) of fig 6.2
(Appendix 6.1's Meq and Beq), and the cable length its integral. The proportional loop closes
the potentiometer alone, L/Lref(ol) = Kps / (s (Meq s + Beq)) (eq 6.2); the PD loop adds the
tachometer, L/Lref(ol) = Kps / (s (Meq s + Beq + Kol·Kfv)) (eq 6.5). Transfer functions are
built from their coefficients (python-control), never through ss2tf.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from sim.flexible import cable_position_gain, cable_rate_gain
from sim.params import RobotParams

__all__ = ["LoopAnalysis", "analyze_loops", "open_loop"]


def open_loop(params: RobotParams, *, rate_feedback: bool) -> ct.TransferFunction:
    """L/Lref(ol) of eq 6.2 (``rate_feedback=False``) or eq 6.5."""
    c, m = params.control, params.motor
    damping = m.viscous_damping_n_s_m + (cable_rate_gain(params) if rate_feedback else 0.0)
    return ct.tf([cable_position_gain(params)], [c.equivalent_mass_kg, damping, 0.0])


@dataclass(frozen=True, kw_only=True)
class LoopAnalysis:
    """The chapter 6 loop figures."""

    proportional_poles: list[complex]
    proportional_damping: float
    proportional_natural_frequency_rad_s: float
    pd_crossover_rad_s: float
    pd_phase_margin_deg: float
    pd_closed_loop_poles: list[complex]


def analyze_loops(params: RobotParams) -> LoopAnalysis:
    """Poles and damping of the proportional loop; crossover, phase margin and closed-loop
    poles of the PD loop."""
    p_closed = ct.feedback(open_loop(params, rate_feedback=False), 1)
    wn, zeta, p_poles = ct.damp(p_closed, doprint=False)
    pd_open = open_loop(params, rate_feedback=True)
    _, pm, _, _, wgc, _ = ct.stability_margins(pd_open)
    pd_poles = ct.poles(ct.feedback(pd_open, 1))
    return LoopAnalysis(
        proportional_poles=[complex(p) for p in p_poles],
        proportional_damping=float(np.min(zeta)),
        proportional_natural_frequency_rad_s=float(np.min(wn)),
        pd_crossover_rad_s=float(wgc),
        pd_phase_margin_deg=float(pm),
        pd_closed_loop_poles=sorted((complex(p) for p in pd_poles), key=abs),
    )
