# Copyright 2026 formation_control developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
One sample's geometry for the `pose` law.

The docking path frame, the neighbours, the mode targets, the speed function S of the
mode potential (M9) and the steering.
"""
from dataclasses import dataclass

import numpy as np

from . import tracking
from .modes import BACKUP, DOCK, STAGE, YIELD
from .. import docking_path, polar
from ...core.potentials import (body_collision_force, body_obstacle_force, collision_force,
                                obstacle_force, wrap_angle)


class SampleGeometry:
    """One sample's geometry: the docking path frame, the neighbours, the mode targets."""

    def __init__(self, law, q, goals, nbrs):
        cfg = law.cfg
        self.g = law.g
        self.cfg, self.goals, self.nbrs, self._q = cfg, goals, nbrs, q
        self.k_dock, self.sigma, self.obstacles = law.k_dock, law.sigma, law.obstacles
        self.s, self.y, self.dth_path, self.k_path = docking_path.frame(q, goals, self.k_dock,
                                                                        self.sigma)
        self.dth = wrap_angle(q[:, 2] - goals[:, 2])
        self.e_goal = np.hypot(q[:, 0] - goals[:, 0], q[:, 1] - goals[:, 1])
        staging = self.g.staging_distance + law.staging_extra
        self.staging = docking_path.point(goals, self.k_dock, self.sigma, -self.sigma * staging)
        self.e_stage = np.hypot(*(self.staging[:, :2] - q[:, :2]).T)
        if law.obstacles is not None:     # where a route round obstacles ends
            self.approach = _approach(law, goals, staging)
        # STAGE's target and drive direction: a route's (law._follow_routes), or these
        self.route_target, self.route_sigma = self.staging, law.sigma
        self.routed = np.zeros(len(q), dtype=bool)
        # "near" on the gap the barrier sees: the bodies' covers (M22)
        dist = np.where(nbrs.mask, cfg.body.cover_gaps(q[:, :3], nbrs.poses), np.inf)
        lower = nbrs.ids < law.ids[:, None]
        self.near = np.any(dist < self.g.near, axis=1)
        self.lower_near = np.any((dist < self.g.near) & lower, axis=1)
        self.lower_in_range = np.any(nbrs.mask & lower, axis=1)
        self.sensed = np.any(nbrs.mask, axis=1)
        self.others = nbrs
        if law.obstacles is not None:     # an obstacle close by counts as a neighbour: YIELD
            clearance = law.obstacles.clearance(q[:, :2])
            self.near = self.near | (clearance < self.g.near)
            self.others = _with_obstacle_points(nbrs, law.obstacles, q, clearance,
                                                self.g.right_hand_radii[1])

    def distance_to_target(self, law):
        mode = law.mode
        return np.where(mode == STAGE, self.e_stage, np.where(
            mode == DOCK, self.e_goal, np.where(
                mode == BACKUP, np.abs(self.s + law.sigma * self.g.backup_distance), np.inf)))

    def targets(self, law):
        """
        Set the mode's target.

        A pose for the polar law (STAGE, YIELD), a line point for DOCK (x* = 0) and BACKUP
        (x* = -sigma 1.5 m), a stretch's end for STAGE along the shortest car path (x* = 0 in
        the stretch's coordinates, tracking.frame).
        """
        mode = law.mode
        self.tracked = law.tracking & (mode == STAGE)
        self._stretches = law.track_array
        self.line = (mode == DOCK) | (mode == BACKUP) | self.tracked
        self.line_frame = self.path_frame(self._q, (self.s, self.y, self.dth_path, self.k_path))
        self.polar_target = np.where((mode == YIELD)[:, None], law.yield_target,
                                     self.route_target)
        self.polar_sigma = np.where(mode == YIELD, law.yield_sigma,
                                    np.where(mode == STAGE, self.route_sigma, law.sigma))
        self.x_star = np.where(mode == BACKUP, -law.sigma * self.g.backup_distance, 0.0)
        self.gain = np.where(self.line, self.g.g_line,
                             np.where(self.routed & (mode == STAGE), self.g.g_route,
                                      self.g.g_polar))
        self.sign = np.where(self.line, 1.0, self.polar_sigma)
        self.geometry = (None if self.line.all()      # only the polar modes need it
                         else polar.polar(self._q, self.polar_target, self.polar_sigma))

    def speed_function(self, q, current=False):
        """
        Return S of each robot's mode potential plus the common barrier.

        S is taken in the robot's driving frame; ``current``: ``q`` is this sample's state (its
        geometry is known).
        """
        force = self._barrier_force(q)

        def on_polar():
            g = self.geometry if current else polar.polar(q, self.polar_target,
                                                          self.polar_sigma)
            return polar.speed_function(g, force, self.cfg.wheelbase)

        def on_line():
            along, lateral, dth, k = self.line_frame if current else self.path_frame(q)
            # d/dt of lam (s - x*)^2 / 2 per unit speed: s' = cos(dth) / (1 - k y) (Frenet);
            # exact wherever DOCK runs (|y| < 1 m, |k| <= 0.3 1/m: 1 - k y >= 0.7) and on a
            # tracked stretch (|y| < 1 m, |k| <= 1 / r_p = 0.41 1/m: 1 - k y >= 0.59);
            # lam = lam_d in DOCK and BACKUP, lam_t on a stretch (M18)
            lam = np.where(self.tracked, self.g.lam_track, self.g.lam_dock)
            return (lam * (along - self.x_star) * np.cos(dth)
                    / np.maximum(1.0 - k * lateral, 0.1)
                    + force[:, 0] * np.cos(q[:, 2]) + force[:, 1] * np.sin(q[:, 2]))

        return _lazy(self.line, on_line, on_polar)

    def _barrier_force(self, q):
        """Return the common barrier's force (M3, M15), on the axles or the covers (M22)."""
        cfg = self.cfg
        body = cfg.body
        if body.is_point:
            return (collision_force(q[:, :2], self.nbrs, cfg.bump, s_goal=np.inf)
                    + obstacle_force(q[:, :2], self.obstacles, cfg.obstacle_bump))
        return (body_collision_force(q, self.nbrs, cfg.bump, body, cfg.wheelbase)
                + body_obstacle_force(q, self.obstacles, cfg.obstacle_bump, body, cfg.wheelbase))

    def path_frame(self, q, docking=None):
        """
        Return (s, y, dth, k) of each robot on the path its line mode tracks.

        The docking path's frame (``docking``: already computed for ``q``), a tracked
        stretch's for STAGE along the shortest car path.
        """
        frame = docking if docking is not None else docking_path.frame(q, self.goals,
                                                                       self.k_dock, self.sigma)
        if not np.any(self.tracked):
            return frame
        on_stretch = tracking.frame(self._stretches, q)
        return tuple(np.where(self.tracked, a, b) for a, b in zip(on_stretch, frame))

    def steering(self, v):
        """phi_d = phi_max tanh(atan(d kappa) / phi_max) with the mode's curvature (S4.3)."""
        cfg = self.cfg
        motion = np.where(v != 0.0, np.sign(v), 1.0)

        def on_polar():
            return self.polar_sigma * polar.curvature(self.geometry, v * self.polar_sigma,
                                                      self._q[:, :2], self.others,
                                                      self.g.right_hand_radii)

        def on_line():
            look = 0.25 + 0.2 * np.abs(v)
            heading_m = self._q[:, 2] + np.where(motion < 0, np.pi, 0.0)
            # keep right of neighbours ahead on the line: track a line shifted to the right
            _, lateral, dth, k_path = self.line_frame
            y_m = motion * lateral + self.g.lane_shift * polar.right_hand(
                self._q[:, :2], heading_m, self.others, self.g.right_hand_radii)
            kappa_m = -self.g.kappa_max * np.tanh(
                (y_m / look ** 2 + 2.0 * np.sin(dth) / look) / self.g.kappa_max)
            return k_path + motion * kappa_m

        kappa = _lazy(self.line, on_line, on_polar)
        # a soft limit centred on the path's own steering angle phi_0 (0 off an arc), so that
        # the arc is tracked without bias: phi_d = phi_0 + w tanh((atan(d kappa) - phi_0) / w)
        phi_0 = np.where(self.line, np.arctan(cfg.wheelbase * self.line_frame[3]), 0.0)
        width = cfg.max_steering - np.abs(phi_0)
        return phi_0 + width * np.tanh((np.arctan(cfg.wheelbase * kappa) - phi_0) / width)


def steering_rate(phi_d, phi, c, k_phi, horizon):
    """
    Return the steering input omega (N,) towards phi_d (N,) from phi (N,) (S4.3).

    omega = c tanh(k_phi (phi_d - phi)), its size cut to |phi_d - phi| / H (H =
    ``horizon``, the longest hold): held for any t <= H, phi + omega t stays between phi
    and phi_d, so |phi| < phi_max whenever |phi_d| < phi_max. The cut acts only where
    c k_phi H > 1 (below ~12 Hz with the defaults).
    """
    error = phi_d - phi
    reach = np.abs(error) / horizon
    return np.clip(c * np.tanh(k_phi * error), -reach, reach)


def _approach(law, goals, staging):
    """
    Return the docking path's point g.approach_distance behind the staging pose (N, 3).

    Nearer (half as far, or the staging pose) where that point lacks the routes' widest
    clearance.
    """
    far, half, near = (docking_path.point(goals, law.k_dock, law.sigma,
                                          -law.sigma * (staging + back))
                       for back in (law.g.approach_distance, 0.5 * law.g.approach_distance,
                                    0.0))

    def clear(p):
        return (law.obstacles.clearance(p[:, :2]) >= law.clearances[0])[:, None]
    point = np.where(clear(half), half, near)
    return np.where(clear(far), far, point)


@dataclass
class Points:
    """Points the right-hand rule keeps on the left: pos (N, K, 2), mask (N, K)."""

    pos: np.ndarray
    mask: np.ndarray


def _with_obstacle_points(nbrs, obstacles, q, clearance, reach):
    """
    Return the neighbours and each robot's nearest obstacle point (``clearance`` (N,) its).

    The point counts where it is within ``reach`` (the right-hand rule's outer radius).
    """
    point = obstacles.nearest_point(q[:, :2], clearance)
    near = clearance < reach
    return Points(np.concatenate([nbrs.pos, point[:, None, :]], axis=1),
                  np.concatenate([nbrs.mask, near[:, None]], axis=1))


def _lazy(mask, when_true, when_false):
    """np.where(mask, when_true(), when_false()), calling only the branches some robot needs."""
    if mask.all():
        return when_true()
    if not mask.any():
        return when_false()
    return np.where(mask, when_true(), when_false())
