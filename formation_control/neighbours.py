"""The sensing model: each robot sees only the robots within its sensing radius R.

Neighbour sets are padded to a common width K so that the controllers stay
vectorised over robots; ``mask`` marks the real entries.
"""
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree


@dataclass
class Neighbours:
    """What each of N robots senses of its K nearest-in-range neighbours."""

    pos: np.ndarray     # (N, K, 2) neighbour positions
    theta: np.ndarray   # (N, K) neighbour headings
    s_goal: np.ndarray  # (N, K) s_f = ||p_if - p_jf||^2 / 2, inf where the goal is unknown
    ids: np.ndarray     # (N, K) neighbour robot ids, -1 for padding
    mask: np.ndarray    # (N, K) bool, True for a real neighbour

    @classmethod
    def empty(cls, n, k=0):
        return cls(np.zeros((n, k, 2)), np.zeros((n, k)), np.full((n, k), np.inf),
                   np.full((n, k), -1, dtype=int), np.zeros((n, k), dtype=bool))


def sense(poses, radius, goals=None):
    """Neighbours of every robot within ``radius`` (spatial index, not all pairs).

    ``poses`` (N, >=3) rows (x, y, theta, ...); ``goals`` (N, >=2) or None, used
    for each pair's s_f.
    """
    poses = np.asarray(poses, dtype=float)
    n = len(poses)
    pairs = cKDTree(poses[:, :2]).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        return Neighbours.empty(n)
    i = np.concatenate([pairs[:, 0], pairs[:, 1]])
    j = np.concatenate([pairs[:, 1], pairs[:, 0]])
    order = np.lexsort((j, i))
    i, j = i[order], j[order]
    counts = np.bincount(i, minlength=n)
    slot = np.arange(len(i)) - np.repeat(np.cumsum(counts) - counts, counts)
    nb = Neighbours.empty(n, int(counts.max()))
    nb.pos[i, slot] = poses[j, :2]
    nb.theta[i, slot] = poses[j, 2]
    nb.ids[i, slot] = j
    nb.mask[i, slot] = True
    if goals is not None:
        g = np.asarray(goals, dtype=float)[:, :2]
        d = g[i] - g[j]
        nb.s_goal[i, slot] = 0.5 * np.sum(d * d, axis=1)
    return nb


def within(own_xy, ids, poses, s_goal, radius):
    """One robot's neighbours among candidates it has heard: those within ``radius`` of
    ``own_xy``. ``ids`` (M,), ``poses`` (M, >=3), ``s_goal`` (M,). Used by the agent node."""
    poses = np.asarray(poses, dtype=float)
    near = np.hypot(poses[:, 0] - own_xy[0], poses[:, 1] - own_xy[1]) <= radius
    k = int(np.count_nonzero(near))
    return Neighbours(poses[near, :2].reshape(1, k, 2), poses[near, 2].reshape(1, k),
                      np.asarray(s_goal, dtype=float)[near].reshape(1, k),
                      np.asarray(ids, dtype=int)[near].reshape(1, k), np.ones((1, k), dtype=bool))
