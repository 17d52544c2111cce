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
STAGE along the shortest car path (`stage_path: reeds_shepp`; controller.md, math M18).

A robot in STAGE plans the Reeds-Shepp path (M17) from its pose onto its docking path, at
the join distance behind the goal, at a planning radius r_p = PLAN_FACTOR r
(reeds_shepp.PLAN_FACTOR), continued along
the docking path to the goal, and cuts it at the cusps into stretches, each driven in one
direction; DOCK takes over in its funnel on the last stretch. It tracks one stretch at a
time with the path potential of DOCK, lam_d s^2 / 2, s the signed arc length to the
stretch's end along the car's heading, so the speed lemma (M9) holds as in DOCK; at a
stretch's end it tracks the next one of its plan.

A stretch is its segments, arcs and straight pieces, as rows (x0, y0, th0, k, u): the start
pose, the curvature k = d th / du and the signed extent u along the car's heading (< 0
driven in reverse). The team's stretches padded to one array (N, S, 5) with empty (u = 0)
segments.
"""
import numpy as np

from .. import docking_path
from ...core import reeds_shepp
from ...core.car_path import CarPlanner
from ...core.potentials import wrap_angle

SKIP = 1.0              # m: a path shorter than this to the join is a wiggle: not driven
END_REACH = 0.1         # m: a stretch is driven when its end is this near
OFF_PATH = 1.0          # m: pushed this far off its stretch, a robot plans again
MAX_REPLANS = 12        # per STAGE
MIN_STRETCH = 0.3       # m: a shorter first stretch of a plan is skipped


class StretchTracker:
    """
    The stretches n robots track in STAGE, a car of ``turning_radius`` r [m].

    Per robot: whether it tracks a stretch (``tracking``), the stretch's segments
    (``segments`` (N, S, 5) padded) and direction, the stretches of its plan still to come
    (``queued``, ``remaining`` how many) and how often it missed its plan in this STAGE.
    ``plans`` (N,) counts each robot's plans over the run.

    At a stretch's end (within END_REACH, or past it) a robot tracks the next stretch of its
    plan. Pushed farther than OFF_PATH from its stretch, or at its plan's end still in STAGE
    (it missed the DOCK funnel), it plans again from where it is, at most MAX_REPLANS times
    per STAGE; after that it tracks nothing and the polar law takes over.
    """

    def __init__(self, n, turning_radius):
        self.turning_radius, self.planner = turning_radius, None
        self.tracking, self.direction = np.zeros(n, dtype=bool), np.ones(n)
        self.segments, self.remaining = np.zeros((n, 1, 5)), np.zeros(n, dtype=int)
        self.queued, self.replans = [[] for _ in range(n)], np.zeros(n, dtype=int)
        self.plans = np.zeros(n, dtype=int)
        self._seen = None               # (q, segments, frame) that follow found this sample

    @property
    def on_last(self):
        """Return which robots track no stretch or the last of their plan, (N,) bool."""
        return ~self.tracking | (self.remaining == 0)

    def use_map(self, obstacles, body, least, prefer):
        """
        Plan round ``obstacles`` (an OccupancyMap, or None) from now on; track nothing.

        A stretch planned before may run through an obstacle. The plans keep ``least`` [m]
        of the ``body``'s cover, preferring ``prefer`` (car_path.CarPlanner).
        """
        self.tracking = np.zeros_like(self.tracking)
        self.planner = (None if obstacles is None else CarPlanner(
            obstacles, body, reeds_shepp.PLAN_FACTOR * self.turning_radius, least, prefer))

    def follow(self, q, fresh, staging, goals, k_dock, sigma, join):
        """
        Move the robots on: plan anew, take the next stretch, or keep the one they track.

        ``q`` (N, >= 3) the poses; ``fresh`` (N,) bool the robots whose STAGE began anew,
        ``staging`` (N,) bool those in STAGE; the plans join the docking paths (``goals``
        (N, 3), ``k_dock``, ``sigma`` (N,)) ``join`` (N,) [m] behind the goals.
        """
        self.tracking &= staging
        self.replans[fresh] = 0
        anew, move_on, self._seen = fresh, np.zeros(len(q), dtype=bool), None
        if np.any(self.tracking):
            self._seen = q, self.segments, frame(self.segments, q)
            s, y, _, _ = self._seen[2]
            off = np.abs(y) > OFF_PATH
            done = self.tracking & ~fresh & ((np.abs(s) < END_REACH)
                                             | (s * self.direction > 0.0) | off)
            self.tracking &= ~done
            move_on = done & ~off & (self.remaining > 0)
            missed = done & ~move_on
            self.replans += missed
            anew = fresh | (missed & (self.replans <= MAX_REPLANS))
        rows = np.flatnonzero(anew)
        taken = dict(zip(rows, self._plan(rows, q, goals, k_dock, sigma, join)))
        taken.update({i: self._next(i) for i in np.flatnonzero(move_on)})
        if taken:                         # the team's stretches padded once per sample
            self.segments = pad([taken.get(j, self.segments[j]) for j in range(len(q))])

    def frame_at(self, q):
        """
        Return frame(segments, q) of the stretches tracked now (N,) each.

        The one follow found at this sample's ``q`` where the stretches are still those.
        """
        if self._seen is not None and self._seen[0] is q and self._seen[1] is self.segments:
            return self._seen[2]
        return frame(self.segments, q)

    def _plan(self, rows, q, goals, k_dock, sigma, join):
        """Plan the stretches of robots ``rows`` from their poses (plans); their first."""
        if not len(rows):
            return []
        found = plans(q[rows, :3], goals[rows], k_dock[rows], sigma[rows], join[rows],
                      self.turning_radius, self.planner)
        self.plans[rows] += 1
        firsts = []
        for i, stretches in zip(rows, found):
            while len(stretches) > 1 and length(stretches[0][0]) < MIN_STRETCH:
                stretches = stretches[1:]         # a wiggle shorter than this is not driven
            self.queued[i] = stretches
            firsts.append(self._next(i))
        return firsts

    def _next(self, i):
        """Take robot i's next planned stretch: track it; return its segments."""
        first, self.direction[i] = self.queued[i].pop(0)
        self.remaining[i], self.tracking[i] = len(self.queued[i]), True
        return first


def plan(pose, goal, k_dock, sigma, join, turning_radius):
    """
    Return the stretches from ``pose`` (3,) to ``goal`` (3,) along the docking path.

    A list of (segments (S, 5), direction +1 forwards / -1 in reverse): the Reeds-Shepp path
    to the docking path's pose ``join`` [m] back (curvature ``k_dock``, direction ``sigma``;
    none where that path is shorter than SKIP), then the docking path to the goal, joined to
    the last stretch where it runs the same way.
    """
    return plans(np.atleast_2d(pose), np.atleast_2d(goal), [k_dock], [sigma], [join],
                 turning_radius)[0]


def plans(poses, goals, k_dock, sigma, join, turning_radius, planner=None):
    """
    Return the stretches of each robot (plan), its shortest car paths found in one pass.

    ``poses``, ``goals`` (M, 3); ``k_dock``, ``sigma``, ``join`` (M,) each robot's. With a
    map's ``planner`` (car_path.CarPlanner, at the planning radius) the car paths keep clear
    of its obstacles; where it finds none, the shortest car path is the plan.
    """
    radius = reeds_shepp.PLAN_FACTOR * turning_radius
    docks = [docking_path.segments(g, k, d, back) for g, k, d, back in zip(goals, k_dock, sigma,
                                                                           join)]
    joins = np.array([dock[0, :3] for dock in docks])
    poses = np.asarray(poses, dtype=float)[:, :3]
    if planner is None:
        paths = reeds_shepp.shortest_paths(poses, joins, radius)
    else:
        paths = [_or_shortest(planner.plan(pose, end), pose, end, radius)
                 for pose, end in zip(poses, joins)]
    return [_stretches(pose, path, dock, radius) for pose, path, dock in zip(poses, paths, docks)]


def _or_shortest(path, pose, end, radius):
    """Return ``path``, or where there is none the shortest car path from pose to end."""
    return reeds_shepp.shortest_path(pose, end, radius) if path is None else path


def _stretches(pose, path, dock, radius):
    """Cut the path (turn, length) from ``pose`` and then the docking path ``dock`` at cusps."""
    if sum(abs(length) for _, length in path) < SKIP:
        path = []                 # at the docking path already: along it from here
    rows, start = [], np.asarray(pose, dtype=float)[:3]
    for turn, length in path:
        rows.append([*start, turn / radius, length])
        start = reeds_shepp.drive(start, turn / radius, length)
    stretches = []
    for row in [*rows, *dock]:
        direction = 1.0 if row[4] > 0.0 else -1.0
        if stretches and stretches[-1][1] == direction:
            stretches[-1][0].append(row)
        else:
            stretches.append(([row], direction))
    return [(np.array(segments), direction) for segments, direction in stretches]


def length(segments):
    """Return the length [m] of a stretch's segments (S, 5)."""
    return float(np.sum(np.abs(segments[:, 4])))


def pad(stretches):
    """Return the stretches' segments (each (S_i, 5)) as one array (N, S, 5), u = 0 padded."""
    k = max(len(s) for s in stretches)
    out = np.zeros((len(stretches), k, 5))
    for i, s in enumerate(stretches):
        out[i, :len(s)] = s
    return out


def frame(segments, q):
    """
    Return each robot's stretch coordinates s, y, dth and the curvature k there, (N,) each.

    s the arc length from the stretch's end along the car's heading (< 0: the end lies
    ahead), y the offset left of the path, dth the heading error, k = d th / ds. Exact on
    arcs and straight pieces; before its start and past its end a stretch runs on along its
    first and last segment. ``segments`` (N, S, 5) padded, ``q`` (N, >= 3) the poses.
    """
    x0, y0, th0, k, extent = np.moveaxis(segments, -1, 0)
    dx, dy = q[:, None, 0] - x0, q[:, None, 1] - y0
    c, s = np.cos(th0), np.sin(th0)
    along, left = c * dx + s * dy, c * dy - s * dx            # in the segment's start frame
    bent = k != 0.0
    kk = np.where(bent, k, 1.0)
    # on an arc: the angle swept round its centre, the distance from it
    swept = np.arctan2(kk * along, 1.0 - kk * left)
    u = np.where(bent, swept / kk, along)
    y = np.where(bent, 1.0 / kk - np.sign(kk) * np.hypot(along, left - 1.0 / kk), left)
    real = extent != 0.0
    count = real.sum(axis=1, keepdims=True)
    index = np.arange(segments.shape[1])
    lo, hi = np.minimum(0.0, extent), np.maximum(0.0, extent)
    foot = reeds_shepp.drive(segments[..., :3], k, np.clip(u, lo, hi))     # nearest point
    # the first segment runs on behind its start, the last past its end
    forwards = extent > 0.0
    first, last = index == 0, index == count - 1
    lo = np.where((first & forwards) | (last & ~forwards), -np.inf, lo)
    hi = np.where((first & ~forwards) | (last & forwards), np.inf, hi)
    inside = np.clip(u, lo, hi)
    gap = np.where(real, np.hypot(q[:, None, 0] - foot[..., 0], q[:, None, 1] - foot[..., 1]),
                   np.inf)
    rows = np.arange(len(q))
    j = np.argmin(gap, axis=1)
    before = np.concatenate([np.zeros((len(q), 1)), np.cumsum(extent, axis=1)], axis=1)
    u_j = inside[rows, j]
    s_out = before[rows, j] + u_j - before[rows, -1]
    heading = th0[rows, j] + k[rows, j] * u_j
    return (s_out, y[rows, j], wrap_angle(q[:, 2] - heading), k[rows, j])
