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

"""The docking path of the `pose` law: coordinates, their derivative, and the choice of k."""
from formation_control.controllers import docking_path as dp
from formation_control.core import formations
from formation_control.core.reeds_shepp import drive
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

GOAL = np.array([[1.0, -2.0, 0.7]])


def at(k, sigma, s):
    return dp.point(GOAL, np.array([k]), np.array([sigma]), np.array([s]))


@settings(max_examples=200, deadline=None)
@given(k=st.sampled_from([0.0, 0.3, -0.3]), sigma=st.sampled_from([1.0, -1.0]),
       xi=st.floats(-9.0, 1.0))
def test_a_path_point_has_path_coordinates_s_0_0(k, sigma, xi):
    q = np.append(at(k, sigma, sigma * xi), 0.0)[None]
    s, y, dth, _ = dp.frame(q, GOAL, np.array([k]), np.array([sigma]))
    assert s[0] == pytest.approx(sigma * xi, abs=1e-9)
    assert y[0] == pytest.approx(0.0, abs=1e-9) and dth[0] == pytest.approx(0.0, abs=1e-9)


def test_the_path_ends_at_the_goal_and_is_straight_with_k_0():
    assert np.allclose(at(0.3, 1.0, 0.0), GOAL)
    p = at(0.0, 1.0, -2.0)[0]
    assert np.allclose(p, [1.0 - 2.0 * np.cos(0.7), -2.0 - 2.0 * np.sin(0.7), 0.7])


@pytest.mark.parametrize('k, sigma', [(0.3, 1.0), (-0.3, 1.0), (0.3, -1.0), (0.0, -1.0)])
def test_arc_length_grows_at_cos_dth_over_1_minus_k_y(k, sigma):
    """
    The Frenet rate the DOCK speed function uses is the exact derivative of s.

    Checked by central differences along the heading at poses off the path (arc and line
    parts).
    """
    rng = np.random.default_rng(3)
    for xi in (-0.5, -1.5, -2.9, -4.0, -6.0, 0.4):
        base = at(k, sigma, sigma * xi)[0]
        lat = rng.uniform(-0.8, 0.8)
        n = np.array([-np.sin(base[2]), np.cos(base[2])])
        q = np.array([[*(base[:2] + lat * n), base[2] + rng.uniform(-0.5, 0.5), 0.0]])
        s, y, dth, kp = dp.frame(q, GOAL, np.array([k]), np.array([sigma]))
        h = 1e-6
        step = h * np.array([np.cos(q[0, 2]), np.sin(q[0, 2]), 0.0, 0.0])
        s_plus = dp.frame(q + step, GOAL, np.array([k]), np.array([sigma]))[0]
        s_minus = dp.frame(q - step, GOAL, np.array([k]), np.array([sigma]))[0]
        fd = (s_plus - s_minus) / (2 * h)
        assert fd[0] == pytest.approx(np.cos(dth[0]) / (1.0 - kp[0] * y[0]), rel=1e-6)
        assert y[0] == pytest.approx(lat, abs=1e-9)


@pytest.mark.parametrize('k, sigma, back', [
    (0.3, 1.0, 4.5), (-0.3, -1.0, 4.5), (0.3, 1.0, 2.0), (0.0, -1.0, 4.5)])
def test_the_segments_drive_along_the_path_onto_the_goal(k, sigma, back):
    """Driven segment by segment, the car passes every path point from ``back`` to the goal."""
    goal = np.array([1.0, -2.0, 0.7])
    rows = dp.segments(goal, k, sigma, back)
    driven = 0.0
    for x0, y0, th0, kk, u in rows:
        for f in np.linspace(0.0, 1.0, 7):
            pose = drive(np.array([x0, y0, th0]), kk, f * u)
            expected = dp.point(goal[None, :], np.array([k]), np.array([sigma]),
                                np.array([-sigma * (back - driven - f * abs(u))]))[0]
            np.testing.assert_allclose(pose, expected, atol=1e-9)
        driven += abs(u)
    assert driven == pytest.approx(back)
    assert np.all(np.sign(rows[:, 4]) == sigma)


def test_sparse_formations_dock_straight():
    goals = formations.polygon(8, 10.0)
    for sigma in (1.0, -1.0):
        assert np.all(dp.choose_curvature(goals, np.full(8, sigma)) == 0.0)


@pytest.mark.parametrize('n, radius', [(16, 10.0), (32, 20.0)])
def test_dense_formations_bend_only_blocked_paths_and_clear_the_other_goals(n, radius):
    """
    Dense formations bend only blocked paths, and the paths clear the other goals.

    Near-tangent goals of a dense polygon have a heading line ~0.4-0.8 m from the next goal,
    inside the 1.5 m barrier; the chosen paths keep more than 1.5 m from every goal.
    """
    goals = formations.polygon(n, radius)
    rng = np.random.default_rng(0)
    sigma = rng.choice([1.0, -1.0], n)
    k = dp.choose_curvature(goals, sigma)
    straight = _clearance(goals, np.zeros(n), sigma)
    assert np.all((k == 0.0) == (straight >= dp.CLEARANCE))
    assert np.any(k != 0.0)
    assert np.all(_clearance(goals, k, sigma) > 1.5)


def _clearance(goals, k, sigma):
    pts = np.stack([dp.point(goals, k, sigma, -sigma * d)[:, :2]
                    for d in np.linspace(0, dp.CHECKED_LENGTH, 201)], axis=1)
    d = np.linalg.norm(pts[:, :, None, :] - goals[None, None, :, :2], axis=-1)
    d[np.arange(len(goals)), :, np.arange(len(goals))] = np.inf
    return d.min(axis=(1, 2))


def test_an_own_goal_alone_is_no_obstacle_and_the_bend_is_capped():
    assert dp.choose_curvature(GOAL, np.array([1.0]), GOAL[:, :2]) == 0.0
    blocked = np.array([[1.0, -2.0], [1.0 - 2.0 * np.cos(0.7), -2.0 - 2.0 * np.sin(0.7)]])
    k = dp.choose_curvature(GOAL, np.array([1.0]), blocked, max_curvature=0.1)
    assert abs(k[0]) == pytest.approx(0.1)
