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
The sensing model: each robot sees only the robots within its sensing radius R.

Neighbour sets are padded to a common width K so that the controllers stay
vectorised over robots; ``mask`` marks the real entries.
"""
from dataclasses import dataclass

import numpy as np

from .potentials import half_square
from .proximity import team_pairs_within


@dataclass
class Neighbours:
    """What each of N robots senses of its K nearest-in-range neighbours."""

    pos: np.ndarray     # (N, K, 2) neighbour positions
    theta: np.ndarray   # (N, K) neighbour headings
    s_goal: np.ndarray  # (N, K) s_f = ||p_if - p_jf||^2 / 2, inf where the goal is unknown
    ids: np.ndarray     # (N, K) neighbour robot ids, -1 for padding
    mask: np.ndarray    # (N, K) bool, True for a real neighbour
    age: np.ndarray     # (N, K) seconds since the pose was taken: 0 if sampled at once
    speed: np.ndarray   # (N, K) the neighbour's speed [m/s], inf where unknown

    @property
    def poses(self):
        """Return the neighbours' x, y, theta stacked as an (N, K, 3) array."""
        return np.concatenate([self.pos, self.theta[..., None]], axis=-1)

    @classmethod
    def empty(cls, n, k=0):
        return cls(np.zeros((n, k, 2)), np.zeros((n, k)), np.full((n, k), np.inf),
                   np.full((n, k), -1, dtype=int), np.zeros((n, k), dtype=bool),
                   np.zeros((n, k)), np.full((n, k), np.inf))


def sense(poses, radius, goals=None, intruders=(), team_size=None, speeds=None):
    """
    Neighbours of every robot within ``radius`` (proximity.team_pairs_within).

    ``poses`` (N, >=3) rows (x, y, theta, ...); ``goals`` (N, >=2) or None, used for each
    pair's s_f. ``intruders`` (J, >=3): poses that are sensed but sense nothing; intruder k
    has id ``team_size`` + k and no known goal (s_f = inf). ``team_size`` (default N): the
    robots are N / team_size independent teams of consecutive rows (a batch of seeded runs),
    each sensing only its own robots, with ids 0..team_size - 1 within it. ``speeds`` (N,)
    the robots' speeds, or None: unknown (an intruder's always is).
    """
    poses = np.asarray(poses, dtype=float)
    n = len(poses)
    team = n if team_size is None else team_size
    if n == 0:
        return Neighbours.empty(0)
    everyone = poses[:, :3].reshape(-1, team, 3)
    if len(intruders):
        extra = np.asarray(intruders, dtype=float)[:, :3]
        everyone = np.concatenate([everyone, np.broadcast_to(extra, (len(everyone),) +
                                                             extra.shape)], axis=1)
    m = everyone.shape[1]
    found = team_pairs_within(everyone[:, :, :2], radius)
    if len(found) == 0:
        return Neighbours.empty(n)
    b = np.concatenate([found[:, 0], found[:, 0]])
    a = np.concatenate([found[:, 1], found[:, 2]])           # a senses c
    c = np.concatenate([found[:, 2], found[:, 1]])
    order = np.argsort((b * m + a) * m + c, kind='stable')   # by robot, then by the sensed
    b, a, c = b[order], a[order], c[order]
    keep = a < team                                          # an intruder senses nothing
    b, a, c = b[keep], a[keep], c[keep]
    i, j = b * team + a, b * team + c
    s_goal = None
    if goals is not None:
        goals = np.asarray(goals, dtype=float)
        robot = c < team
        s_goal = np.full(len(i), np.inf)
        s_goal[robot] = half_square(goals[i[robot], :2] - goals[j[robot], :2])
    known = None
    if speeds is not None:
        robot = c < team
        known = np.full(len(i), np.inf)
        known[robot] = np.asarray(speeds, dtype=float)[j[robot]]
    return from_pairs(n, i, c, everyone[b, c], s_goal, speed=known)


def from_pairs(n, i, ids, poses, s_goal=None, age=None, speed=None):
    """
    Build padded neighbours of n robots from pairs sorted by ``i``.

    Robot i[p] senses robot ids[p] at poses[p] (x, y, theta), with s_f s_goal[p] (default
    unknown: inf), a pose age[p] seconds old (default 0), driving at speed[p] (default
    unknown: inf).
    """
    counts = np.bincount(i, minlength=n)
    slot = np.arange(len(i)) - np.repeat(np.cumsum(counts) - counts, counts)
    nb = Neighbours.empty(n, int(counts.max()) if len(i) else 0)
    nb.pos[i, slot] = poses[:, :2]
    nb.theta[i, slot] = poses[:, 2]
    nb.ids[i, slot] = ids
    nb.mask[i, slot] = True
    if s_goal is not None:
        nb.s_goal[i, slot] = s_goal
    if age is not None:
        nb.age[i, slot] = age
    if speed is not None:
        nb.speed[i, slot] = speed
    return nb
