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
Which points are near which: pairs within a radius, nearest points.

Small sets compare every pair (numpy); large ones use scipy's k-d tree (cKDTree), imported
only then: its import costs ~0.3 s, more than a whole run of the paper's 8 robots spends on
the pairs, and up to ALL_PAIRS_MAX_N points every pair is faster than a tree anyway. A
distance is sqrt(dx^2 + dy^2) either way, so both give the same answer bit for bit
(test_proximity.py checks them against each other). Shapes: points (N, 2) [m].
"""
import functools

import numpy as np

ALL_PAIRS_MAX_N = 24        # points: every pair compared up to here (faster than a tree)
ALL_DISTANCES_MAX = 10 ** 6  # point-site distances: all computed up to this many (~10 ms)


def pairs_within(xy, radius):
    """Return every pair (M, 2) of rows of ``xy`` (N, 2), i < j, at most ``radius`` apart."""
    xy = np.asarray(xy, dtype=float)
    n = len(xy)
    if n > ALL_PAIRS_MAX_N:
        from scipy.spatial import cKDTree
        return cKDTree(xy).query_pairs(radius, output_type='ndarray')
    i, j = _all_pairs(n)
    close = _distance(xy[i], xy[j]) <= radius
    return np.column_stack([i[close], j[close]])


def team_pairs_within(xy, radius):
    """
    Return every pair within ``radius`` inside each team of ``xy`` (B, M, 2).

    As rows (team, i, j), i < j (P, 3): the pairs pairs_within finds in each team, the
    teams of up to ALL_PAIRS_MAX_N points compared all at once.
    """
    xy = np.asarray(xy, dtype=float)
    teams, m = xy.shape[:2]
    if m > ALL_PAIRS_MAX_N:
        found = [pairs_within(team, radius) for team in xy]
        return np.vstack([np.zeros((0, 3), dtype=int)] + [
            np.column_stack([np.full(len(pairs), b), pairs]) for b, pairs in enumerate(found)])
    i, j = _all_pairs(m)
    team, pair = np.nonzero(_distance(xy[:, i], xy[:, j]) <= radius)
    return np.column_stack([team, i[pair], j[pair]])


def nearest_other(xy):
    """Return each row's distance (N,) to the nearest other row of ``xy`` (N >= 2, 2), and it."""
    xy = np.asarray(xy, dtype=float)
    n = len(xy)
    if n > ALL_PAIRS_MAX_N:
        from scipy.spatial import cKDTree
        d, k = cKDTree(xy).query(xy, k=2)
        return d[:, 1], k[:, 1]
    d = _distance(xy[:, None, :], xy[None, :, :])
    np.fill_diagonal(d, np.inf)
    k = np.argmin(d, axis=1)
    return d[np.arange(n), k], k


def team_nearest_other(xy):
    """
    Return each point's distance to the nearest other point of its team, (B, M).

    ``xy`` (B, M, 2): B teams of M points (M >= 2, or inf); nearest_other's answer per team,
    the teams of up to ALL_PAIRS_MAX_N points compared all at once.
    """
    xy = np.asarray(xy, dtype=float)
    if xy.shape[1] > ALL_PAIRS_MAX_N:
        return np.array([nearest_other(team)[0] for team in xy])
    d = _distance(xy[:, :, None, :], xy[:, None, :, :])
    d[:, np.arange(xy.shape[1]), np.arange(xy.shape[1])] = np.inf
    return d.min(axis=2)


def nearest(points, sites, k):
    """
    Return the distances (P, k) from each of ``points`` (P, 2) to its k nearest ``sites`` (M, 2).

    And their indices (P, k), nearest first (k <= M).
    """
    points, sites = np.asarray(points, dtype=float), np.asarray(sites, dtype=float)
    if len(points) * len(sites) > ALL_DISTANCES_MAX:
        from scipy.spatial import cKDTree
        d, idx = cKDTree(sites).query(points, k=k)
        return d.reshape(len(points), k), idx.reshape(len(points), k)
    d = _distance(points[:, None, :], sites[None, :, :])
    idx = np.argsort(d, axis=1, kind='stable')[:, :k]
    return np.take_along_axis(d, idx, axis=1), idx


@functools.lru_cache(maxsize=8)
def _all_pairs(n):
    return np.triu_indices(n, 1)


def _distance(a, b):
    d = a - b
    return np.sqrt(d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1])
