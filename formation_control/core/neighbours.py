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
from dataclasses import dataclass, fields

import numpy as np

from .potentials import half_square
from .proximity import pairs_within


@dataclass
class Neighbours:
    """What each of N robots senses of its K nearest-in-range neighbours."""

    pos: np.ndarray     # (N, K, 2) neighbour positions
    theta: np.ndarray   # (N, K) neighbour headings
    s_goal: np.ndarray  # (N, K) s_f = ||p_if - p_jf||^2 / 2, inf where the goal is unknown
    ids: np.ndarray     # (N, K) neighbour robot ids, -1 for padding
    mask: np.ndarray    # (N, K) bool, True for a real neighbour
    age: np.ndarray     # (N, K) seconds since the pose was taken: 0 if sampled at once

    @classmethod
    def empty(cls, n, k=0):
        return cls(np.zeros((n, k, 2)), np.zeros((n, k)), np.full((n, k), np.inf),
                   np.full((n, k), -1, dtype=int), np.zeros((n, k), dtype=bool),
                   np.zeros((n, k)))


def sense(poses, radius, goals=None):
    """
    Neighbours of every robot within ``radius`` (proximity.pairs_within).

    ``poses`` (N, >=3) rows (x, y, theta, ...); ``goals`` (N, >=2) or None, used
    for each pair's s_f.
    """
    poses = np.asarray(poses, dtype=float)
    n = len(poses)
    pairs = pairs_within(poses[:, :2], radius)
    if len(pairs) == 0:
        return Neighbours.empty(n)
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    order = np.argsort(i * n + j, kind='stable')     # by i, then j
    i, j = i[order], j[order]
    s_goal = None
    if goals is not None:
        goals = np.asarray(goals, dtype=float)
        s_goal = half_square(goals[i, :2] - goals[j, :2])
    return from_pairs(n, i, j, poses[j], s_goal)


def sense_with_intruders(poses, radius, goals, intruders):
    """
    Neighbours of N robots within ``radius``, among them intruders (K, 3) that sense nothing.

    Intruder k has id N + k and no known goal (s_f = inf). ``goals`` (N, >=2).
    """
    n = len(poses)
    if not len(intruders):
        return sense(poses, radius, goals)
    everyone = np.vstack([np.asarray(poses, dtype=float)[:, :3], intruders])
    unknown = np.full((len(intruders), 2), np.inf)
    nb = sense(everyone, radius, np.vstack([np.asarray(goals, dtype=float)[:, :2], unknown]))
    return Neighbours(*(getattr(nb, f.name)[:n] for f in fields(Neighbours)))


def from_pairs(n, i, ids, poses, s_goal=None, age=None):
    """
    Build padded neighbours of n robots from pairs sorted by ``i``.

    Robot i[p] senses robot ids[p] at poses[p] (x, y, theta), with s_f s_goal[p] (default
    unknown: inf), a pose age[p] seconds old (default 0).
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
    return nb
