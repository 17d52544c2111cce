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
The sample-time safety filter: no two bodies closer than a margin, at any rate (math S4.4).

Symbols (math S4.4): m the margin ``safety_margin``, H = max(hold_limit T, hold_min_time) the
longest hold, c the speed bound, kappa = tan(phi_max) / d the largest curvature. Each robot's
body lies in a disc of radius rho about its cover centre C (M20); lambda and alpha (M21) bound
how fast and how far off the car's direction of travel C moves. s_ij the distance between
the centres of i and j, e_ij the unit vector from C_j to C_i, beta_ij the angle between robot
i's direction of travel and e_ij, a_ij the age of j's pose (0 when every robot is sampled at
once), g_ij = s_ij - 2 rho - m - c a_ij the room beyond the margin.

    (M12)  w_ij = lambda max(0, -cos(min(pi, beta_ij + c kappa H + alpha)))
    (M13)  |V_i| <= min_j g_ij^+ / (2 H w_ij)     (no bound where w_ij = 0)

Only the speed is scaled (never its sign, never the steering), so the speed lemma (M9) still
holds; a robot moving away from or alongside its neighbours is not slowed. Static obstacles
(a map) do not move, and the distance to them is 1-Lipschitz: with d_i the clearance of C_i
and r the map's resolution (the clearance's error),

    (M14)  |V_i| <= (d_i - rho - m - r)^+ / (lambda H)

An intruder (an id >= num_robots) takes no half of the gap and may advance c H on it
within a hold, so robot i keeps the whole rest to itself:

    (M13i) |V_i| <= (g_iI - c H)^+ / (H w_iI)

A car that brakes (max_deceleration b, M1c) cannot stand still at once: with D(v) = v^2 / (2 b)
and the neighbours' speeds v_j (c where unknown), the filter keeps the largest target speed
whose hold and braking fit (M13b, M14b):

    (M13b) w_ij L_i + lambda D(v_i')
               <= max(lambda D(v_i), (g_ij + lambda D(v_i) - lambda D(v_j)) / 2)
    (M14b) lambda L_i + lambda D(v_i') <= max(lambda D(v_i), d_i - rho - m - r)

with L_i the path the car drives within H towards the target and v_i' its speed at H.
"""
import numpy as np

from ..core import acceleration

BISECTIONS = 40     # halvings of the target speed: |V| to 1e-12 of itself


def closing_rate(xy, theta, v, nbrs, turn, lam=1.0, nbr_xy=None):
    """
    Return w_ij (M12), (N, K): the most robot i's cover centre closes on j's per unit speed.

    ``xy`` (N, 2) the centres, ``theta`` (N,) the headings, ``v`` (N,) speeds (their sign is
    the direction of travel), ``turn`` = c kappa H + alpha, ``lam`` lambda (M21); ``nbr_xy``
    (N, K, 2) the neighbours' centres (default their positions). Zero where j is padding;
    also the distances s_ij.
    """
    rel = xy[:, None, :] - (nbrs.pos if nbr_xy is None else nbr_xy)
    s = np.hypot(rel[..., 0], rel[..., 1])
    direction = np.where(v < 0.0, -1.0, 1.0)[:, None]
    along = direction * (rel[..., 0] * np.cos(theta[:, None])
                         + rel[..., 1] * np.sin(theta[:, None]))
    beta = np.arccos(np.clip(along / np.where(s > 0.0, s, 1.0), -1.0, 1.0))
    w = lam * np.maximum(0.0, -np.cos(np.minimum(np.pi, beta + turn)))
    return np.where(nbrs.mask, np.where(s > 0.0, w, lam), 0.0), s


def speed_bound(q, v, nbrs, margin, horizon, turn, c, first_intruder=np.inf):
    """
    Return the bound (M13, M13i) on |V_i| of point robots, (N,); inf where nothing bounds.

    ``margin`` m, ``horizon`` H [s], ``turn`` c kappa H, ``c`` the speed bound; ``nbrs.age``
    the age of each sensed pose: a silent neighbour may be anywhere within c a_ij of it.
    Neighbours with an id >= ``first_intruder`` (the number of robots) are intruders.
    """
    w, s = closing_rate(q[:, :2], q[:, 2], v, nbrs, turn)
    return _bound(w, _room(s, margin, c, horizon, nbrs, first_intruder),
                  nbrs.ids >= first_intruder, horizon)


def _room(s, margin, c, horizon, nbrs, first_intruder):
    """g_ij^+, less c H for an intruder (M13, M13i)."""
    intruder = nbrs.ids >= first_intruder
    return np.maximum(0.0, s - margin - c * nbrs.age - np.where(intruder, c * horizon, 0.0))


def _bound(w, room, intruder, horizon):
    share = np.where(intruder, 1.0, 2.0)
    bound = np.divide(room, share * horizon * w, out=np.full_like(w, np.inf), where=w > 0.0)
    return bound.min(axis=1, initial=np.inf)


class SafetyFilter:
    """
    (M13) and (M14), or with braking (M13b) and (M14b), with a configuration's m, H, c, map.

    ``cuts`` counts the speeds cut: 0 before the first cut, then one count per robot (N,).
    """

    def __init__(self, cfg, obstacles=None):
        self.margin, self.horizon, self.c = cfg.safety_margin, cfg.hold_horizon, cfg.gain_c
        self.first_intruder = cfg.num_robots          # its id and the larger: intruders (M13i)
        self.obstacles = obstacles          # an OccupancyMap, or None
        self.body = cfg.body
        self.lam, alpha = self.body.centre_motion(cfg.max_curvature)
        self.turn = cfg.gain_c * cfg.max_curvature * self.horizon + alpha
        self.accel, self.decel = cfg.acceleration_limits
        self.cuts = 0

    def __call__(self, q, u, nbrs):
        """
        Return ``u`` (N, 2) with each |V| cut to its bound; omega is kept.

        ``q`` (N, >=3) the states, with the car's speed v in column 4 where it brakes.
        """
        v = u[:, 0]
        xy, nbr_xy = self._centres(q, nbrs)
        w, s = closing_rate(xy, q[:, 2], v, nbrs, self.turn, self.lam, nbr_xy)
        room = _room(s - 2.0 * self.body.radius_cover, self.margin, self.c, self.horizon, nbrs,
                     self.first_intruder)
        clearance = None
        if self.obstacles is not None:
            clearance = (self.obstacles.clearance(xy) - self.body.radius_cover - self.margin
                         - self.obstacles.resolution)
        if np.isfinite(self.decel):
            target = self._braking(q[:, 4], v, w, room, nbrs, clearance)
        else:
            target = self._no_inertia(v, w, room, nbrs, clearance)
        cut = target != v
        if not np.any(cut):
            return u
        self.cuts = self.cuts + cut
        return np.column_stack([target, u[:, 1]])

    def _centres(self, q, nbrs):
        """Return the cover centres of the robots and of their neighbours (None: their axles)."""
        if not np.any(self.body.centre):
            return q[:, :2], None
        return self.body.centres(q[:, :3]), self.body.centres(nbrs.poses)

    def _no_inertia(self, v, w, room, nbrs, clearance):
        """(M13), (M13i), (M14): the largest |V| that keeps the margin over one hold."""
        bound = _bound(w, room, nbrs.ids >= self.first_intruder, self.horizon)
        if clearance is not None:
            bound = np.minimum(bound, np.maximum(clearance, 0.0) / (self.lam * self.horizon))
        cut = np.abs(v) > bound
        return np.where(cut, np.sign(v) * np.where(cut, bound, 0.0), v)

    def _braking(self, v0, v, w, room, nbrs, clearance):
        """
        (M13b), (M14b): the largest target |V| <= the law's whose hold and stop fit.

        A target of 0 (brake now) always fits where the last sample's did (math S4.4); the
        left sides grow with the target, so it is found by bisection.
        """
        lam, decel = self.lam, self.decel
        stop = lam * acceleration.braking_distance(v0, decel)
        intruder = nbrs.ids >= self.first_intruder
        unknown = np.where(np.isfinite(nbrs.speed), np.abs(nbrs.speed), self.c)
        theirs = lam * acceleration.braking_distance(np.minimum(unknown, self.c), decel)
        cap = np.where(intruder, room, np.maximum(stop[:, None],
                                                  0.5 * (room + stop[:, None] - theirs)))
        # reversing within the hold: the car first drives the other way, any direction counts
        w = np.where(nbrs.mask, np.where((v0 * v < 0.0)[:, None], lam, w), 0.0)
        cap_o = None if clearance is None else np.maximum(stop, clearance)

        def fits(speed):
            end, _, path = acceleration.ramp(v0, speed, self.horizon, self.accel, decel)
            tail = lam * acceleration.braking_distance(end, decel)
            ok = np.all((w * path[:, None] + tail[:, None] <= cap) | ~nbrs.mask, axis=1)
            return ok if cap_o is None else ok & (lam * path + tail <= cap_o)

        whole = fits(v)
        if np.all(whole):
            return v
        lo, hi = np.zeros_like(v), np.abs(v)
        sign = np.sign(v)
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            ok = fits(sign * mid)
            lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
        return np.where(whole, v, sign * lo)
