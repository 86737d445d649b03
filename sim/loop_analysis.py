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
from sim.units import INCH_M, LBF_N

__all__ = [
    "APPENDIX_6_1_GAIN_TOLERANCE",
    "APPENDIX_6_1_POSITION_GAIN_N_M",
    "APPENDIX_6_1_RATE_GAIN_N_S_M",
    "LOOP_TOLERANCE",
    "PD_CLOSED_LOOP_POLES_RAD_S",
    "PD_CROSSOVER_RAD_S",
    "PD_PHASE_MARGIN_DEG",
    "PREFILTER_HZ",
    "PROPORTIONAL_DAMPING",
    "PROPORTIONAL_POLE_RAD_S",
    "LoopAnalysis",
    "analyze_loops",
    "open_loop",
]

# The thesis' chapter 6 figures, as tests/reference/test_chapter6_loops.py and ``spar report``
# compare them.

LOOP_TOLERANCE = 0.10
"""Relative tolerance on the chapter 6 loop figures (the issue's ±10% for figs 6.3, 6.5, 6.6:
values read off Bode plots and a root locus, or printed to two figures)."""
APPENDIX_6_1_POSITION_GAIN_N_M = 3328.0 * LBF_N / INCH_M
"""Appendix 6.1: Kps = Kol·Klv = 3328 lbf/in."""
APPENDIX_6_1_RATE_GAIN_N_S_M = 80.0 * LBF_N / INCH_M
"""Appendix 6.1: the PD loop's rate gain Kol·Kfv = K03·Kv·Ksa·Kf = 80 lbf/(in/s) (the
appendix's Kvs = 177 uses K02 for K03; see ``sim.flexible.cable_rate_gain``)."""
APPENDIX_6_1_GAIN_TOLERANCE = 0.01
"""The appendix rounds its gains to three figures."""
PROPORTIONAL_POLE_RAD_S = 188.0
"""Fig 6.3 / ch 6: at open-loop gain 1000 "wild underdamped poles at a 188 rad/sec"."""
PROPORTIONAL_DAMPING = 0.04
"""Fig 6.3: "... with a damping ratio of .04"."""
PD_CROSSOVER_RAD_S = 44.0
"""Fig 6.5: "crossover frequency and bandwidth of about 44 rad/s (7 hz)"."""
PD_PHASE_MARGIN_DEG = 90.0
"""Fig 6.5: "The system is overdamped with 90 degrees phase margin"."""
PD_CLOSED_LOOP_POLES_RAD_S = (44.0, 790.0)
"""Fig 6.6: "the closed loop bandwidth appears as two real poles at 44 r/s and 790 r/s"."""
PREFILTER_HZ = 1.0
"""Ch 6: "a single pole filter at 6.2 r/s (1hz)"."""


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
