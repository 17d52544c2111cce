"""The peer table an agent process senses from (pure: no ROS)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from formation_control.neighbours import sense
from formation_control.peer_table import PeerTable

S = 1_000_000_000       # one second in ns


def full_table(poses, goals, now=0):
    table = PeerTable(len(poses), timeout=10.0)
    for j, (pose, goal) in enumerate(zip(poses, goals)):
        table.hear_pose(j, pose, now)
        table.hear_goal(j, goal)
    return table


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 12), st.floats(0.5, 4.0), st.integers(0, 2 ** 31))
def test_every_robot_senses_what_the_simulators_neighbour_search_gives(n, radius, seed):
    rng = np.random.default_rng(seed)
    poses = np.column_stack([rng.uniform(-3, 3, (n, 2)), rng.uniform(-np.pi, np.pi, n)])
    goals = np.column_stack([rng.uniform(-5, 5, (n, 2)), np.zeros(n)])
    table = full_table(poses, goals)
    ref = sense(poses, radius, goals)
    for me in range(n):
        nb, heard = table.neighbours(me, poses[me, :2], 0, radius)
        assert heard == n - 1
        want = ref.ids[me][ref.mask[me]]
        order = np.argsort(nb.ids[0])
        np.testing.assert_array_equal(nb.ids[0][order], np.sort(want))
        keep = np.argsort(want)
        np.testing.assert_allclose(nb.pos[0][order], ref.pos[me][ref.mask[me]][keep])
        np.testing.assert_allclose(nb.theta[0][order], ref.theta[me][ref.mask[me]][keep])
        np.testing.assert_allclose(nb.s_goal[0][order], ref.s_goal[me][ref.mask[me]][keep])
        assert nb.mask.all()


def test_a_robot_never_senses_itself_nor_one_silent_past_the_timeout():
    table = PeerTable(3, timeout=2.0)
    table.put(0, (0.0, 0.0, 0.0), 0)
    table.hear_pose(1, (0.5, 0.0, 0.0), 0)
    table.hear_pose(2, (0.0, 0.5, 0.0), 1 * S)
    nb, heard = table.neighbours(0, (0.0, 0.0), 2 * S, radius=5.0)
    assert heard == 2 and sorted(nb.ids[0]) == [1, 2]
    nb, heard = table.neighbours(0, (0.0, 0.0), 2 * S + 1, radius=5.0)
    assert heard == 1 and list(nb.ids[0]) == [2]          # robot 1 heard 2 s + 1 ns ago
    nb, heard = table.neighbours(0, (0.0, 0.0), 10 * S, radius=5.0)
    assert heard == 0 and nb.ids.shape == (1, 0)
    table.hear_pose(1, (9.0, 0.0, 0.0), 10 * S)           # heard again, but outside R
    nb, heard = table.neighbours(0, (0.0, 0.0), 10 * S, radius=5.0)
    assert heard == 1 and nb.ids.shape == (1, 0)


def test_goal_distances_are_infinite_until_both_goals_are_known():
    table = PeerTable(3, timeout=1.0)
    assert np.isinf(table.goal_distances(0)).all()
    table.hear_goal(0, (1.0, 0.0, 0.0))
    table.hear_goal(2, (1.0, 2.0, 0.5))
    np.testing.assert_array_equal(table.goal_distances(0), [0.0, np.inf, 2.0])  # 0.5 * 2^2
    np.testing.assert_array_equal(table.known_goals(0), [[1.0, 0.0], [1.0, 2.0]])
    np.testing.assert_array_equal(table.known_goals(2), [[1.0, 2.0], [1.0, 0.0]])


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
    assert table.neighbours(0, (0.0, 0.0), S // 20 - 1, 5.0)[1] == 0
    nb, heard = table.neighbours(0, (0.0, 0.0), S // 20, 5.0)
    assert heard == 1 and nb.pos[0, 0, 0] == 1.0


@pytest.mark.parametrize("fraction", [0.0, 0.2, 1.0])
def test_the_drop_fraction_of_pose_messages_is_lost(fraction):
    table = PeerTable(2, timeout=1e-9, drop_fraction=fraction, seed=3)
    kept = 0
    for k in range(5000):
        table.hear_pose(1, (float(k), 0.0, 0.0), k)
        kept += table.heard_at[1] == k
    assert abs(kept / 5000 - (1 - fraction)) < 0.02
