"""The Viser 3D scene of the robot, view-only, updated from the telemetry ring at 30 Hz.

Viser runs its own server on a loopback port; the console serves Viser's client page under
``/viser/`` and relays its WebSocket behind the console's token (``server.app``), so one port
is all a user exposes. Each frame is one ``atomic()`` update: the base disc and tie points, the
three cables coloured by tension (slack red), the spine — the cylinder along the gimbal angles
and the rod bent to the endpoint as the flexible model has it — the endpoint, the setpoint as a
ghost, a trail of the last three seconds, and the workspace boundary.
"""

from __future__ import annotations

import itertools
import math
import threading
from typing import Any

import numpy as np
import viser

from server.telemetry import TelemetryRing
from sim.kinematics import FloatArray, endpoint_from_spherical, tie_points
from sim.params import RobotParams

__all__ = ["RobotScene"]

FRAME_RATE_HZ = 30.0
TRAIL_S = 3.0
SLACK_RGB = (230, 40, 40)


def _tension_rgb(tension_n: float, full_n: float) -> tuple[int, int, int]:
    """Blue (light) to orange (heavy) with the tension; red when slack."""
    if tension_n <= 0.0:
        return SLACK_RGB
    share = min(tension_n / full_n, 1.0)
    return (int(40 + 215 * share), int(140 + 40 * share), int(255 - 215 * share))


def _spine_points(params: RobotParams, sample: dict[str, Any]) -> FloatArray:
    """Pivot, cylinder top along the gimbal angles, a rod point bent toward the endpoint."""
    t1, t2 = sample["theta1_rad"], sample["theta2_rad"]
    axis = np.array([math.sin(t1) * math.sin(t2), -math.cos(t2), math.cos(t1) * math.sin(t2)])
    top = axis * (params.masses.cylinder_length_m - params.masses.cylinder_pivot_offset_m)
    end = np.asarray(sample["endpoint_m"])
    straight = axis * sample["spine_length_m"]
    # the rod leaves the cylinder along its axis and bends toward the endpoint
    middle = top + 0.5 * (straight - top) + 0.25 * (end - straight)
    return np.stack([np.zeros(3), top, middle, end])


def _boundary(params: RobotParams) -> FloatArray:
    """Line segments (n, 2, 3) outlining the workspace: the angle-limit circles at the shortest
    and longest spine, and meridians between them."""
    geo = params.geometry
    segments = []
    alphas = np.linspace(0.0, 2.0 * math.pi, 49)
    for radius in (geo.spine_length_min_m, geo.spine_length_max_m):
        ring = endpoint_from_spherical(radius, geo.spine_angle_max_rad, alphas)
        segments += [np.stack([a, b]) for a, b in itertools.pairwise(ring)]
        betas = np.linspace(0.0, geo.spine_angle_max_rad, 9)
        for alpha in alphas[:-1:6]:
            arc = endpoint_from_spherical(radius, betas, alpha)
            segments += [np.stack([a, b]) for a, b in itertools.pairwise(arc)]
    for alpha in alphas[:-1:6]:
        a = endpoint_from_spherical(geo.spine_length_min_m, geo.spine_angle_max_rad, alpha)
        b = endpoint_from_spherical(geo.spine_length_max_m, geo.spine_angle_max_rad, alpha)
        segments.append(np.stack([a, b]))
    return np.array(segments)


class RobotScene:
    """Owns the Viser server and animates the robot from the ring."""

    def __init__(self, params: RobotParams, ring: TelemetryRing) -> None:
        self.params, self.ring = params, ring
        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.port = self.server.get_port()
        self.server.gui.configure_theme(dark_mode=True, show_logo=False, show_share_button=False)
        scene = self.server.scene
        scene.set_up_direction("+z")
        rb = params.geometry.base_radius_m
        self._ties = tie_points(rb)
        scene.add_cylinder(
            "/base/disc", radius=rb, height=0.004, color=(70, 70, 80), position=(0.0, 0.0, -0.002)
        )
        for k, tie in enumerate(self._ties, start=1):
            scene.add_icosphere(f"/base/tie{k}", radius=0.015, color=(200, 200, 200), position=tie)
        scene.add_line_segments(
            "/workspace",
            _boundary(params),
            colors=(90, 90, 120),
            thickness=1.0,
            thickness_units="screen",
        )
        start = np.zeros((3, 2, 3))
        self.cables = scene.add_line_segments(
            "/robot/cables", start, colors=np.zeros((3, 2, 3), dtype=np.uint8), thickness=0.004
        )
        self.spine = scene.add_spline_catmull_rom(
            "/robot/spine", np.zeros((4, 3)), thickness=0.012, color=(220, 220, 220)
        )
        self.endpoint = scene.add_icosphere("/robot/endpoint", radius=0.02, color=(255, 200, 30))
        self.setpoint = scene.add_icosphere(
            "/robot/setpoint", radius=0.02, color=(120, 220, 255), opacity=0.4
        )
        self.trail = scene.add_line_segments(
            "/robot/trail",
            np.zeros((1, 2, 3)),
            colors=(255, 200, 30),
            thickness=1.5,
            thickness_units="screen",
        )
        self._trail: list[FloatArray] = []
        self.frames = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._animate, name="spar-scene", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.server.stop()

    def _animate(self) -> None:
        period = 1.0 / FRAME_RATE_HZ
        while not self._stop.wait(period):
            sample = self.ring.latest()
            if sample is not None:
                self.draw(sample)

    def draw(self, sample: dict[str, Any]) -> None:
        """One frame from one telemetry sample."""
        end = np.asarray(sample["endpoint_m"], dtype=float)
        self._trail.append(end)
        del self._trail[: max(0, len(self._trail) - int(TRAIL_S * FRAME_RATE_HZ))]
        full = self.params.amplifier.continuous_current_a * self.params.motor.force_constant_n_a
        colors = np.array(
            [[_tension_rgb(t, full)] * 2 for t in sample["cable_tension_n"]], dtype=np.uint8
        )
        segments = np.stack([np.stack([tie, end]) for tie in self._ties])
        trail = np.array(self._trail)
        with self.server.atomic():
            self.cables.points = segments
            self.cables.colors = colors
            self.spine.points = _spine_points(self.params, sample).astype(np.float32)
            self.endpoint.position = tuple(end)
            self.setpoint.position = tuple(sample["setpoint_m"])
            if len(trail) >= 2:
                self.trail.points = np.stack([trail[:-1], trail[1:]], axis=1)
        self.frames += 1
