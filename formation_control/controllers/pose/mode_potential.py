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
Each robot's mode potential Phi_m at one sample: its target, S (M9) and the steering to it.

STAGE and YIELD pursue a pose by the polar law (M10); DOCK (x* = 0), BACKUP (x* = -sigma
backup_distance) and STAGE along a tracked stretch (x* = 0 at the stretch's end, M18) hold
a line potential lam (s - x*)^2 / 2 on a path. S adds the common barrier (barrier.py).
"""
import numpy as np

from .modes import BACKUP, DOCK, STAGE, YIELD
from .. import docking_path, polar


class LinePaths:
    """
    The paths the line modes run on: the docking paths, or a tracked stretch in STAGE.

    ``goals`` (N, 3), ``k_dock``, ``sigma`` (N,) the docking paths; ``tracked`` (N,) bool the
    robots on a stretch, ``stretches`` the tracking.StretchTracker of the stretches.
    """

    def __init__(self, goals, k_dock, sigma, tracked, stretches):
        self.goals, self.k_dock, self.sigma = goals, k_dock, sigma
        self.tracked, self.stretches = tracked, stretches

    def frame(self, q, docking=None):
        """Return (s, y, dth, k) (N,) each on each robot's path; ``docking``: known for q."""
        frame = docking if docking is not None else docking_path.frame(q, self.goals,
                                                                       self.k_dock, self.sigma)
        if not np.any(self.tracked):
            return frame
        on_stretch = self.stretches.frame_at(q)
        return tuple(np.where(self.tracked, a, b) for a, b in zip(on_stretch, frame))


class ModePotential:
    """
    The mode potentials of n robots at the states ``q`` (N, 4) of one sample.

    ``sample`` its SampleGeometry; ``mode`` (N,) the modes; ``stage`` STAGE's (target poses
    (N, 3), drive directions (N,), routed (N,) bool) from a route or the staging pose;
    ``yield_to`` YIELD's (target poses, drive directions); ``paths`` LinePaths (their
    ``sigma``: the docking directions); ``barrier`` a Barrier; ``gains`` the law's gains;
    ``max_steering`` phi_max [rad].
    """

    def __init__(self, q, sample, mode, stage, yield_to, paths, barrier, gains, max_steering):
        self.q, self.nbrs, self.others = q, sample.nbrs, sample.others
        self.paths, self.barrier = paths, barrier
        self.gains, self.max_steering = gains, max_steering
        self.line = (mode == DOCK) | (mode == BACKUP) | paths.tracked
        self.line_frame = paths.frame(q, (sample.s, sample.y, sample.dth_path, sample.k_path))
        target, stage_sigma, routed = stage
        sigma = paths.sigma
        self.polar_target = np.where((mode == YIELD)[:, None], yield_to[0], target)
        self.polar_sigma = np.where(mode == YIELD, yield_to[1],
                                    np.where(mode == STAGE, stage_sigma, sigma))
        self.x_star = np.where(mode == BACKUP, -sigma * gains.backup_distance, 0.0)
        self.gain = np.where(self.line, gains.g_line,
                             np.where(routed & (mode == STAGE), gains.g_route, gains.g_polar))
        self.sign = np.where(self.line, 1.0, self.polar_sigma)
        self.polar = (None if self.line.all()      # only the polar modes need it
                      else polar.polar(q, self.polar_target, self.polar_sigma))

    def speed(self, c, s0):
        """Return the speed lemma's V = -c sign tanh(g S) (M9) for S = ``s0`` (N,)."""
        return -c * self.sign * np.tanh(self.gain * s0)

    def speed_function(self, q, current=False):
        """
        Return S of each robot's mode potential plus the common barrier.

        S is taken in the robot's driving frame; ``current``: ``q`` is this sample's state (its
        geometry is known).
        """
        force = self.barrier.force(q, self.nbrs)

        def on_polar():
            g = self.polar if current else polar.polar(q, self.polar_target, self.polar_sigma)
            return polar.speed_function(g, force, self.barrier.wheelbase)

        def on_line():
            along, lateral, dth, k = self.line_frame if current else self.paths.frame(q)
            # d/dt of lam (s - x*)^2 / 2 per unit speed: s' = cos(dth) / (1 - k y) (Frenet);
            # exact wherever DOCK runs (|y| < 1 m, |k| <= 0.3 1/m: 1 - k y >= 0.7) and on a
            # tracked stretch (|y| < 1 m, |k| <= 1 / r_p = 0.41 1/m: 1 - k y >= 0.59);
            # lam = lam_d in DOCK and BACKUP, lam_t on a stretch (M18)
            lam = np.where(self.paths.tracked, self.gains.lam_track, self.gains.lam_dock)
            return (lam * (along - self.x_star) * np.cos(dth)
                    / np.maximum(1.0 - k * lateral, 0.1)
                    + force[:, 0] * np.cos(q[:, 2]) + force[:, 1] * np.sin(q[:, 2]))

        return _lazy(self.line, on_line, on_polar)

    def steering(self, v):
        """phi_d = phi_max tanh(atan(d kappa) / phi_max) with the mode's curvature (S4.3)."""
        wheelbase, q = self.barrier.wheelbase, self.q
        motion = np.where(v != 0.0, np.sign(v), 1.0)

        def on_polar():
            return self.polar_sigma * polar.curvature(self.polar, v * self.polar_sigma,
                                                      q[:, :2], self.others,
                                                      self.gains.right_hand_radii)

        def on_line():
            look = 0.25 + 0.2 * np.abs(v)
            heading_m = q[:, 2] + np.where(motion < 0, np.pi, 0.0)
            # keep right of neighbours ahead on the line: track a line shifted to the right
            # (of robots only: a path keeps its clearance from the obstacles, M23)
            _, lateral, dth, k_path = self.line_frame
            y_m = motion * lateral + self.gains.lane_shift * polar.right_hand(
                q[:, :2], heading_m, self.nbrs, self.gains.right_hand_radii)
            kappa_m = -self.gains.kappa_max * np.tanh(
                (y_m / look ** 2 + 2.0 * np.sin(dth) / look) / self.gains.kappa_max)
            return k_path + motion * kappa_m

        kappa = _lazy(self.line, on_line, on_polar)
        # a soft limit centred on the path's own steering angle phi_0 (0 off an arc), so that
        # the arc is tracked without bias: phi_d = phi_0 + w tanh((atan(d kappa) - phi_0) / w)
        phi_0 = np.where(self.line, np.arctan(wheelbase * self.line_frame[3]), 0.0)
        width = self.max_steering - np.abs(phi_0)
        return phi_0 + width * np.tanh((np.arctan(wheelbase * kappa) - phi_0) / width)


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


def _lazy(mask, when_true, when_false):
    """np.where(mask, when_true(), when_false()), calling only the branches some robot needs."""
    if mask.all():
        return when_true()
    if not mask.any():
        return when_false()
    return np.where(mask, when_true(), when_false())
