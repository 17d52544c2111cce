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

"""Every pair against scipy's k-d tree: the same pairs and nearest points, bit for bit."""
from formation_control.core import proximity
import numpy as np
import pytest
from scipy.spatial import cKDTree


@pytest.fixture(params=[2, 9, 24])
def points(request):
    """Points in a disc the size of the paper's start disc and beyond, some in a clump."""
    rng = np.random.default_rng(request.param)
    xy = rng.uniform(-2.0, 2.0, (request.param, 2))
    xy[: request.param // 3] *= 0.05
    return xy


def test_pairs_within_are_the_trees_pairs(points):
    for radius in (0.1, 1.0, 2.0, 10.0):
        tree = cKDTree(points).query_pairs(radius, output_type='ndarray')
        mine = proximity.pairs_within(points, radius)
        assert mine.shape[1] == 2 and np.all(mine[:, 0] < mine[:, 1])
        assert sorted(map(tuple, mine.tolist())) == sorted(map(tuple, tree.tolist()))


def test_nearest_other_is_the_trees_second_neighbour(points):
    d, k = cKDTree(points).query(points, k=2)
    mine_d, mine_k = proximity.nearest_other(points)
    assert np.array_equal(mine_d, d[:, 1]) and np.array_equal(mine_k, k[:, 1])


def test_nearest_sites_are_the_trees(points):
    sites = points[::2]
    k = min(2, len(sites))
    queries = np.random.default_rng(0).uniform(-3.0, 3.0, (50, 2))
    d, idx = cKDTree(sites).query(queries, k=k)
    mine_d, mine_idx = proximity.nearest(queries, sites, k)
    assert np.array_equal(mine_d, d.reshape(50, k))
    assert np.array_equal(mine_idx, idx.reshape(50, k))


def test_the_large_sets_take_the_tree_and_agree(monkeypatch, points):
    """Above the thresholds the same functions ask the tree: both ways give one answer."""
    small = (proximity.pairs_within(points, 1.0), proximity.nearest_other(points),
             proximity.nearest(points, points[:5], 2))
    monkeypatch.setattr(proximity, 'ALL_PAIRS_MAX_N', 1)
    monkeypatch.setattr(proximity, 'ALL_DISTANCES_MAX', 1)
    large = (proximity.pairs_within(points, 1.0), proximity.nearest_other(points),
             proximity.nearest(points, points[:5], 2))
    assert sorted(map(tuple, small[0].tolist())) == sorted(map(tuple, large[0].tolist()))
    for a, b in zip(small[1] + small[2], large[1] + large[2]):
        assert np.array_equal(a, b)


def test_no_points_no_pairs():
    assert proximity.pairs_within(np.zeros((0, 2)), 1.0).shape == (0, 2)
    assert proximity.pairs_within(np.zeros((1, 2)), 1.0).shape == (0, 2)


@pytest.mark.parametrize('size', [1, 8, 30])
def test_team_pairs_are_each_teams_own_pairs(size):
    """Five teams of ``size`` overlapping in one disc: the pairs within each team only."""
    xy = np.random.default_rng(size).uniform(-2.0, 2.0, (5, size, 2))
    found = proximity.team_pairs_within(xy, 1.0)
    assert found.shape[1] == 3
    for team in range(5):
        own = found[found[:, 0] == team, 1:]
        alone = proximity.pairs_within(xy[team], 1.0)
        assert sorted(map(tuple, own.tolist())) == sorted(map(tuple, alone.tolist()))
    assert len(found) == sum(len(proximity.pairs_within(t, 1.0)) for t in xy)
