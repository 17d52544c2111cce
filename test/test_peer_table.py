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

"""The peer table an agent process senses from (pure: no ROS)."""
from formation_control.core.neighbours import sense
from formation_control.core.peer_table import PeerTable
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

S = 1_000_000_000       # one second in ns


def full_table(poses, goals, now=0):
    table = PeerTable(len(poses), timeout=10.0)
    for j, (pose, goal) in enumerate(zip(poses, goals)):
        table.hear_pose(j, pose, now)
        table.hear_goal(j, goal)
    return table


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 12), st.floats(0.5, 4.0), st.integers(0, 2 ** 31), st.data())
def test_a_team_senses_what_the_simulators_neighbour_search_gives(n, radius, seed, data):
    """
    A team senses what the simulator's neighbour search gives.

    Any subset of robots, stepped together, senses exactly what neighbours.sense gives those
    rows of the whole team.
    """
    rng = np.random.default_rng(seed)
    poses = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    goals = np.column_stack([rng.uniform(-5, 5, (n, 2)), np.zeros(n)])
    table = full_table(poses, goals)
    team = np.array(sorted(data.draw(st.sets(st.integers(0, n - 1), min_size=1))))
    nb, heard = table.neighbours(team, poses[team, :2], 0, radius)
    ref = sense(poses, radius, goals)
    np.testing.assert_array_equal(heard, n - 1)
    for row, me in enumerate(team):
        got, want = nb.mask[row], ref.mask[me]
        np.testing.assert_array_equal(nb.ids[row][got], ref.ids[me][want])
        np.testing.assert_allclose(nb.pos[row][got], ref.pos[me][want])
        np.testing.assert_allclose(nb.theta[row][got], ref.theta[me][want])
        np.testing.assert_allclose(nb.s_goal[row][got], ref.s_goal[me][want])
        assert not nb.mask[row][got.sum():].any()          # real entries first, then padding


def sensed(table, me, now, radius=5.0):
    nb, heard = table.neighbours([me], [(0.0, 0.0)], now, radius)
    return sorted(nb.ids[0][nb.mask[0]]), int(heard[0])


def test_a_robot_never_senses_itself_nor_one_silent_past_the_timeout():
    table = PeerTable(3, timeout=2.0)
    table.put(0, (0.0, 0.0, 0.0), 0)
    table.hear_pose(1, (0.5, 0.0, 0.0), 0)
    table.hear_pose(2, (0.0, 0.5, 0.0), 1 * S)
    assert sensed(table, 0, 2 * S) == ([1, 2], 2)
    assert sensed(table, 0, 2 * S + 1) == ([2], 1)         # robot 1 heard 2 s + 1 ns ago
    assert sensed(table, 0, 10 * S) == ([], 0)
    table.hear_pose(1, (9.0, 0.0, 0.0), 10 * S)           # heard again, but outside R
    assert sensed(table, 0, 10 * S) == ([], 1)


def test_s_goal_is_infinite_until_both_goals_are_known():
    table = PeerTable(3, timeout=1.0)
    for j in range(3):
        table.hear_pose(j, (0.1 * j, 0.0, 0.0), 0)
    nb, _ = table.neighbours([0], [(0.0, 0.0)], 0, 5.0)
    assert np.isinf(nb.s_goal[0]).all()
    table.hear_goal(0, (1.0, 0.0, 0.0))
    table.hear_goal(2, (1.0, 2.0, 0.5))
    nb, _ = table.neighbours([0], [(0.0, 0.0)], 0, 5.0)
    np.testing.assert_array_equal(nb.ids[0], [1, 2])
    np.testing.assert_array_equal(nb.s_goal[0], [np.inf, 2.0])   # 0.5 * 2^2
    np.testing.assert_array_equal(table.known_goals(), [[1.0, 0.0], [1.0, 2.0]])


def test_listeners_hear_of_a_goal_change_once():
    table = PeerTable(2, timeout=1.0)
    heard = []
    table.goal_listeners.append(heard.append)
    table.hear_goal(1, (1.0, 2.0, 0.0))
    table.hear_goal(1, (1.0, 2.0, 0.0))                    # the same goal again: latched resend
    table.hear_goal(0, (3.0, 2.0, 0.0))
    table.hear_goal(1, (1.0, 2.5, 0.0))
    assert heard == [1, 0, 1]


def test_a_delayed_pose_counts_as_heard_only_after_the_delay():
    table = PeerTable(2, timeout=10.0, delay=0.05)
    table.hear_pose(1, (1.0, 0.0, 0.0), 0)
    assert sensed(table, 0, S // 20 - 1) == ([], 0)
    assert sensed(table, 0, S // 20) == ([1], 1)
    assert table.poses[1, 0] == 1.0


@pytest.mark.parametrize('fraction', [0.0, 0.2, 1.0])
def test_the_drop_fraction_of_pose_messages_is_lost(fraction):
    table = PeerTable(2, timeout=1e-9, drop_fraction=fraction, seed=3)
    kept = 0
    for k in range(5000):
        table.hear_pose(1, (float(k), 0.0, 0.0), k)
        kept += table.heard_at[1] == k
    assert abs(kept / 5000 - (1 - fraction)) < 0.02


def test_the_speed_bound_from_two_poses_is_never_below_the_cars_speed():
    """
    A braking car's speed heard through its poses (M13b): the bound covers the true speed.

    A car with acceleration limits under random targets and steering, its pose put every
    20 ms; at every put, and 0.1 s later (the pose aged), the bound >= |v|.
    """
    from formation_control.core import models
    a = b = 4.0
    kappa = np.tan(0.8) / 0.325
    car = models.Car(0.325, 0.8, a, b)
    table = PeerTable(2, timeout=1.0, car=(kappa, max(a, b)))
    rng = np.random.default_rng(0)
    q = car.initial([[0.0, 0.0, 0.0]])
    ns, tight = 0, []
    for k in range(500):
        if k % 25 == 0:
            u = np.array([[rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)]])
        q = car.advance(q, u, 0.02, 0.005)
        ns += 20_000_000
        table.put(1, car.pose(q)[0], ns)
        bound = table.speed_bound(np.array([1]), ns)[0]
        assert k == 0 or bound >= abs(q[0, 4]) - 1e-9
        tight.append(bound - abs(q[0, 4]))
        later = table.speed_bound(np.array([1]), ns + 100_000_000)[0]
        assert later == pytest.approx(bound + 0.1 * max(a, b))
    assert np.median(tight[1:]) < 0.1                  # and not loose: within 0.1 m/s
    assert np.isinf(PeerTable(2, timeout=1.0).speed_bound(np.array([1]), ns)[0])
