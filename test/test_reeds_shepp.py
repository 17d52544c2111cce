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
The shortest car path's length (M17): OMPL's Reeds-Shepp distance, closed forms, the metric.

OMPL (``pip install ompl``) is the independent reference; the closed forms are the ones a
reader can check by hand.
"""
from formation_control.core import params
from formation_control.core.metrics import Metrics
from formation_control.core.reeds_shepp import (drive, shortest_length, shortest_path,
                                                shortest_paths)
from formation_control.sim.simulator import Simulation
import numpy as np
from ompl import base as ob
import pytest

RADIUS = params.validate({}).turning_radius        # 1.63 m


def ompl_length(start, goal, radius):
    space = ob.ReedsSheppStateSpace(radius)
    a, b = space.allocState(), space.allocState()
    lengths = []
    for p, q in zip(start, goal):
        for state, pose in ((a, p), (b, q)):
            state.setX(pose[0])
            state.setY(pose[1])
            state.setYaw(pose[2])
        lengths.append(space.distance(a, b))
    return np.array(lengths)


def test_the_length_equals_ompls_on_a_grid_of_pose_pairs():
    """13 x 13 positions x 9 headings from the origin, and 2000 random pairs of start and goal."""
    grid = np.array([(x, y, h) for x in np.linspace(-3, 3, 13) for y in np.linspace(-3, 3, 13)
                     for h in np.linspace(-np.pi, np.pi, 9)])
    rng = np.random.default_rng(7)
    starts = np.vstack([np.zeros_like(grid), np.column_stack(
        [rng.uniform(-2, 2, (2000, 2)), rng.uniform(-np.pi, np.pi, 2000)])])
    goals = np.vstack([grid, np.column_stack(
        [rng.uniform(-8, 8, (2000, 2)), rng.uniform(-np.pi, np.pi, 2000)])])
    for radius in (RADIUS, 0.5):
        np.testing.assert_allclose(shortest_length(starts, goals, radius),
                                   ompl_length(starts, goals, radius), rtol=0, atol=1e-9)


@pytest.mark.parametrize('goal, length', [
    ((5.0, 0.0, 0.0), 5.0),                                  # straight ahead
    ((-5.0, 0.0, 0.0), 5.0),                                 # straight back
    ((RADIUS, RADIUS, np.pi / 2), RADIUS * np.pi / 2),       # a quarter turn to the left
    ((RADIUS, -RADIUS, -np.pi / 2), RADIUS * np.pi / 2),     # ... to the right
    ((0.0, 0.0, 0.0), 0.0)])
def test_closed_forms(goal, length):
    assert shortest_length(np.zeros(3), np.array(goal), RADIUS)[0] == pytest.approx(length)


def test_the_length_is_at_least_the_straight_distance_and_symmetric():
    rng = np.random.default_rng(3)
    a = np.column_stack([rng.uniform(-5, 5, (500, 2)), rng.uniform(-np.pi, np.pi, 500)])
    b = np.column_stack([rng.uniform(-5, 5, (500, 2)), rng.uniform(-np.pi, np.pi, 500)])
    length = shortest_length(a, b, RADIUS)
    assert np.all(length >= np.hypot(*(a[:, :2] - b[:, :2]).T) - 1e-9)
    np.testing.assert_allclose(length, shortest_length(b, a, RADIUS), atol=1e-9)


def test_the_metric_is_distance_driven_over_the_shortest_length():
    """A robot driven straight 4 m to a goal 4 m ahead: efficiency 1; lower bound 4 m / c."""
    metrics = Metrics(np.array([[4.0, 0.0, 0.0]]), car=(RADIUS, 2.0))
    for x in np.linspace(0.0, 4.0, 41):
        metrics.observe(0.0, np.array([[x, 0.0, 0.0]]))
    s = metrics.summary()
    assert s['path_efficiency']['mean'] == pytest.approx(1.0)
    assert s['t_conv_lower_bound'] == pytest.approx(2.0)


def test_the_simulator_reports_the_path_efficiency():
    sim = Simulation(params.validate({'duration': 2.0}))
    for k in range(sim.steps + 1):
        sim.step(k)
    s = sim.summary()
    assert 0.0 < s['path_efficiency']['mean'] <= s['path_efficiency']['max']
    assert s['t_conv_lower_bound'] > 0.0


def test_the_shortest_path_drives_from_the_start_onto_the_goal_at_its_length():
    rng = np.random.default_rng(11)
    for _ in range(300):
        start = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi)]
        goal = np.r_[rng.uniform(-6, 6, 2), rng.uniform(-np.pi, np.pi)]
        path = shortest_path(start, goal, RADIUS)
        pose = start
        for turn, length in path:
            pose = drive(pose, turn / RADIUS, length)
        np.testing.assert_allclose(pose[:2], goal[:2], atol=1e-9)
        assert abs(np.angle(np.exp(1j * (pose[2] - goal[2])))) < 1e-9
        assert sum(abs(length) for _, length in path) == pytest.approx(
            shortest_length(start, goal, RADIUS)[0], abs=1e-9)


def test_the_paths_of_many_pairs_at_once_are_each_pairs_own_exactly():
    """One vectorised pass (the law plans a team's paths so) gives every pair's own path."""
    rng = np.random.default_rng(12)
    starts = np.column_stack([rng.uniform(-3, 3, (200, 2)), rng.uniform(-np.pi, np.pi, 200)])
    goals = np.column_stack([rng.uniform(-6, 6, (200, 2)), rng.uniform(-np.pi, np.pi, 200)])
    together = shortest_paths(starts, goals, RADIUS)
    assert together == [shortest_path(a, b, RADIUS) for a, b in zip(starts, goals)]
    assert len({len(path) for path in together}) > 1      # words of different lengths


def test_drive_on_an_arc_and_a_line():
    quarter = drive(np.zeros(3), 1.0 / RADIUS, RADIUS * np.pi / 2)
    np.testing.assert_allclose(quarter, [RADIUS, RADIUS, np.pi / 2], atol=1e-12)
    back = drive(np.array([1.0, 2.0, np.pi / 2]), 0.0, np.array([-1.0, 2.0]))
    np.testing.assert_allclose(back, [[1.0, 1.0, np.pi / 2], [1.0, 4.0, np.pi / 2]], atol=1e-12)
