"""The robot model of Spar: parameters and presets, kinematics, statics and workspace.

Everything here is in SI units (m, N, kg, s, rad) and is a pure function of a frozen parameter
object (:class:`sim.params.RobotParams`) and plain arrays of state; nothing here does I/O.
Frames, signs and numbering follow ``docs/conventions.md`` and the thesis (eq 3.1, fig 3.1,
Appendix 3.1).
"""
