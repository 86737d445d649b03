"""``sim.chapter10.Sweep``'s comparisons on hand-made studies (the reference tests see only the
model's, where every comparison holds)."""

from __future__ import annotations

from sim.chapter10 import NO_OSCILLATION, Robot, Sweep


def _sweep(
    parallel_end: tuple[float, ...],
    parallel_base: tuple[float, ...],
    serial_end: tuple[float, ...],
    serial_base: tuple[float, ...],
) -> Sweep:
    robots: tuple[Robot, Robot] = ("parallel", "serial")
    return Sweep(
        parameter="rod_stiffness_scale",
        values=(1.0, 10.0),
        endpoint_magnitude={
            (robot, loaded): end
            for robot, end in zip(robots, (parallel_end, serial_end), strict=True)
            for loaded in (False, True)
        },
        base_magnitude={
            (robot, loaded): base
            for robot, base in zip(robots, (parallel_base, serial_base), strict=True)
            for loaded in (False, True)
        },
    )


def test_below_everywhere_needs_every_value() -> None:
    sweep = _sweep((0.1, 0.2), (0.3, 0.4), (0.2, 0.3), (0.1, 0.5))
    assert sweep.below_everywhere("parallel", "serial")
    assert not sweep.below_everywhere("serial", "parallel")
    assert not sweep.below_everywhere("serial", "parallel", base=True)  # 0.5 > 0.4 at 10×


def test_endpoint_against_base_by_robot_and_leaves_out_no_oscillation() -> None:
    still = NO_OSCILLATION / 2
    sweep = _sweep((0.1, 0.2), (0.3, 0.4), (0.2, still), (0.1, still))
    assert sweep.endpoint_against_base("parallel")  # θe < θ1
    assert sweep.endpoint_against_base("serial")  # θe > θ1, and a case that does not swing
    flipped = _sweep((0.3, 0.2), (0.1, 0.4), (0.1, 0.3), (0.2, 0.1))
    assert not flipped.endpoint_against_base("parallel")
    assert not flipped.endpoint_against_base("serial")
