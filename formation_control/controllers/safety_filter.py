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
The sample-time safety filter: no pair closer than a margin, at any rate (math S4.4).

Symbols (math S4.4): m the margin ``safety_margin``, H = max(hold_limit T, hold_min_time) the
longest hold, c the speed bound, kappa = tan(phi_max) / d the largest curvature, s_ij the
distance to neighbour j, e_ij the unit vector from j to i, beta_ij the angle between robot
i's direction of travel and e_ij, a_ij the age of j's pose (0 when every robot is sampled at once).

    (M12)  w_ij = max(0, -cos(min(pi, beta_ij + c kappa H)))
    (M13)  |V_i| <= min_j (s_ij - m - c a_ij)^+ / (2 H w_ij)     (no bound where w_ij = 0)

Only the speed is scaled (never its sign, never the steering), so the speed lemma (M9) still
holds; a robot moving away from or alongside its neighbours is not slowed. Static obstacles
(a map) do not move, and the distance to them is 1-Lipschitz: with d_i robot i's clearance
and r the map's resolution (the clearance's error),

    (M14)  |V_i| <= (d_i - m - r)^+ / H

An intruder (an id >= num_robots) takes no half of the gap and may advance c H on it
within a hold, so robot i keeps the whole rest to itself:

    (M13i) |V_i| <= (s_iI - m - c a_iI - c H)^+ / (H w_iI)
"""
import numpy as np


def closing_rate(q, v, nbrs, turn):
    """
    Return w_ij (M12), (N, K): the most robot i's travel can close on j per unit speed.

    ``q`` (N, >=3) states (x, y, theta, ...), ``v`` (N,) speeds (their sign is the direction
    of travel), ``turn`` = c kappa H the most the heading can turn within one hold; zero
    where j is padding.
    """
    rel = q[:, None, :2] - nbrs.pos
    s = np.hypot(rel[..., 0], rel[..., 1])
    direction = np.where(v < 0.0, -1.0, 1.0)[:, None]
    along = direction * (rel[..., 0] * np.cos(q[:, None, 2]) + rel[..., 1] * np.sin(q[:, None, 2]))
    beta = np.arccos(np.clip(along / np.where(s > 0.0, s, 1.0), -1.0, 1.0))
    w = np.maximum(0.0, -np.cos(np.minimum(np.pi, beta + turn)))
    return np.where(nbrs.mask, np.where(s > 0.0, w, 1.0), 0.0), s


def speed_bound(q, v, nbrs, margin, horizon, turn, c, team=np.inf):
    """
    Return the bound (M13, M13i) on |V_i|, (N,); inf for a robot nothing bounds.

    ``margin`` m, ``horizon`` H [s], ``turn`` c kappa H, ``c`` the speed bound; ``nbrs.age``
    the age of each sensed pose: a silent neighbour may be anywhere within c a_ij of it.
    Neighbours with an id >= ``team`` (the number of robots) are intruders.
    """
    w, s = closing_rate(q, v, nbrs, turn)
    intruder = nbrs.ids >= team
    gap = np.maximum(0.0, s - margin - c * nbrs.age - np.where(intruder, c * horizon, 0.0))
    share = np.where(intruder, 1.0, 2.0)
    bound = np.divide(gap, share * horizon * w, out=np.full_like(w, np.inf), where=w > 0.0)
    return bound.min(axis=1, initial=np.inf)


class SafetyFilter:
    """
    (M13) and (M14) with a configuration's m, H, c and map.

    ``cuts`` counts the speeds cut: 0 before the first cut, then one count per robot (N,).
    """

    def __init__(self, cfg, obstacles=None):
        self.margin, self.horizon, self.c = cfg.safety_margin, cfg.hold_horizon, cfg.gain_c
        self.team = cfg.num_robots          # ids from here on are intruders (M13i)
        self.obstacles = obstacles          # an OccupancyMap, or None
        self.turn = cfg.gain_c * np.tan(cfg.max_steering) / cfg.wheelbase * self.horizon
        self.cuts = 0

    def __call__(self, q, u, nbrs):
        """Return ``u`` (N, 2) with each |V| cut to its bound (M13); omega is kept."""
        v = u[:, 0]
        bound = speed_bound(q, v, nbrs, self.margin, self.horizon, self.turn, self.c,
                            self.team)
        if self.obstacles is not None:
            room = self.obstacles.clearance(q[:, :2]) - self.margin - self.obstacles.resolution
            bound = np.minimum(bound, np.maximum(room, 0.0) / self.horizon)     # (M14)
        cut = np.abs(v) > bound
        if not np.any(cut):
            return u
        self.cuts = self.cuts + cut
        return np.column_stack([np.where(cut, np.sign(v) * np.where(cut, bound, 0.0), v),
                                u[:, 1]])
