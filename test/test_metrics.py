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
The run's measures (core.metrics) against plain loops that share no code with them.

Collisions are counted, separations are the closest pair's distance, and the summary of a
simulated run agrees with its trajectory.csv read back with the csv module alone.
"""
import csv
import itertools
import json
import math

from formation_control.core.footprint import Body
from formation_control.core.metrics import (CAPTURE_DISTANCE, COLLISION_DISTANCE, Metrics,
                                            SlotErrors, TRACKING_DISTANCE)
import numpy as np
import pytest

GOALS = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [0.0, 5.0, 0.0]])


def closest_pair_by_loops(points):
    return min(math.dist(p, q) for p, q in itertools.combinations(points, 2))


@pytest.mark.parametrize('gap, collisions', [(0.05, 1), (COLLISION_DISTANCE - 1e-9, 1),
                                             (COLLISION_DISTANCE + 1e-9, 0), (0.5, 0)])
def test_two_robots_closer_than_the_collision_distance_are_a_collision(gap, collisions):
    metrics = Metrics(GOALS)
    poses = np.array([[1.0, 1.0, 0.0], [1.0 + gap, 1.0, 0.0], [4.0, 4.0, 0.0]])
    metrics.observe(0.0, poses)
    metrics.observe(0.1, poses + [0.0, 3.0, 0.0])      # further samples keep the count
    summary = metrics.summary()
    assert summary['collisions'] == collisions
    assert summary['min_separation'] == pytest.approx(gap)


@pytest.mark.parametrize('gap, collisions', [(0.05, 1), (COLLISION_DISTANCE - 1e-9, 1),
                                             (COLLISION_DISTANCE + 1e-9, 0), (0.5, 0)])
def test_two_bodies_closer_than_the_collision_distance_are_a_collision(gap, collisions):
    """Two 0.6 x 0.3 m boxes side by side, ``gap`` apart (M19): the gap, not the axles."""
    body = Body.of('[[0.45, 0.15], [0.45, -0.15], [-0.15, -0.15], [-0.15, 0.15]]', 0.0)
    metrics = Metrics(GOALS, body=body)
    poses = np.array([[1.0, 1.0, 0.0], [1.0, 1.3 + gap, 0.0], [4.0, 4.0, 0.0]])
    metrics.observe(0.0, poses)
    summary = metrics.summary()
    assert summary['collisions'] == collisions
    assert summary['min_separation'] == pytest.approx(gap)


def test_the_smallest_separation_over_a_run_is_the_closest_pair_ever(tmp_path):
    rng = np.random.default_rng(4)
    metrics = Metrics(GOALS)
    runs = [np.column_stack([rng.uniform(-2, 2, (3, 2)), np.zeros(3)]) for _ in range(50)]
    for k, poses in enumerate(runs):
        metrics.observe(0.02 * k, poses)
    want = min(closest_pair_by_loops(p[:, :2].tolist()) for p in runs)
    assert metrics.summary()['min_separation'] == pytest.approx(want, rel=1e-12)


def test_a_simulated_runs_summary_agrees_with_its_trajectory_read_back(tmp_path):
    """formation-sim's summary.json against trajectory.csv, read with csv and loops alone."""
    from formation_control.core import params
    from formation_control.sim import simulator
    cfg = params.validate({'num_robots': 4, 'seed': 2, 'duration': 20.0})
    simulator.run(cfg, str(tmp_path), plots=False)
    summary = json.loads((tmp_path / 'summary.json').read_text())
    samples = {}
    with open(tmp_path / 'trajectory.csv', newline='') as fh:
        for row in csv.DictReader(fh):
            samples.setdefault(row['t'], []).append((float(row['x']), float(row['y'])))
    closest = min(closest_pair_by_loops(points) for points in samples.values())
    assert summary['min_separation'] == pytest.approx(closest, rel=1e-9)
    near = {frozenset(pair) for points in samples.values()
            for pair in itertools.combinations(range(len(points)), 2)
            if math.dist(points[min(pair)], points[max(pair)]) < COLLISION_DISTANCE}
    assert summary['collisions'] == len(near)


def test_slot_errors_capture_once_every_error_stays_below_the_capture_distance():
    """Two teams of two; robot 1 of team 0 leaves its slot once, at t = 2 (closed forms)."""
    errors = SlotErrors(2)
    slots = np.array([[0.0, 0.0], [0.0, 3.0], [10.0, 0.0], [10.0, 3.0]])
    for t in range(6):
        off = np.zeros((4, 2))
        off[1] = [0.0, 1.0 if t <= 2 else 0.1 * (t - 1)]    # 1 m off until t = 2, then less
        off[3] = [0.2, 0.0]                            # team 1: 0.2 m off, always
        errors.observe(float(t), slots + off, slots)
    first = errors.summary(0)
    assert first['capture_time'] == 3.0 and first['capture_distance'] == CAPTURE_DISTANCE
    after = np.array([0.0, 0.2, 0.0, 0.3, 0.0, 0.4])           # t = 3, 4, 5
    assert first['slot']['max'] == pytest.approx(0.4, abs=1e-6)
    assert first['slot']['median'] == pytest.approx(np.median(after), abs=1e-6)
    assert first['slot']['p95'] == pytest.approx(np.percentile(after, 95), abs=1e-6)
    # the shape: |3 + 0.1 (t - 1) - 3| for t = 3, 4, 5
    assert first['shape']['max'] == pytest.approx(0.4)
    assert first['shape']['median'] == pytest.approx(0.3)
    second = errors.summary(1)
    assert second['capture_time'] == 0.0 and second['slot']['max'] == pytest.approx(0.2)
    # 0.2 m off along x, beside a slot 3 m away along y: sqrt(9.04) - 3
    assert second['shape']['max'] == pytest.approx(math.hypot(3.0, 0.2) - 3.0)


def test_the_tracking_statistics_leave_the_capture_transient_out():
    """Robot 1 closes 1.0, 0.3, 0.04, 0.03, 0.02 m: captured at t = 1, tracking from t = 2."""
    errors = SlotErrors(2)
    slots = np.array([[0.0, 0.0], [0.0, 3.0]])
    for t, off in enumerate([1.0, 0.3, 0.04, 0.03, 0.02]):
        errors.observe(float(t), slots + [[0.0, 0.0], [off, 0.0]], slots)
    summary = errors.summary(0)
    assert summary['capture_time'] == 1.0
    assert summary['slot']['max'] == pytest.approx(0.3)
    tracking = summary['tracking']
    assert tracking['time'] == 2.0 and tracking['distance'] == TRACKING_DISTANCE
    after = [0.0, 0.04, 0.0, 0.03, 0.0, 0.02]
    assert tracking['slot']['max'] == pytest.approx(0.04)
    assert tracking['slot']['p95'] == pytest.approx(np.percentile(after, 95), abs=1e-6)
    assert tracking['slot']['median'] == pytest.approx(np.median(after), abs=1e-6)
    errors.observe(5.0, slots + [[0.0, 0.0], [0.2, 0.0]], slots)     # off again, captured
    assert errors.summary(0)['tracking'] is None


def test_a_team_that_ends_off_its_slots_was_never_captured():
    errors = SlotErrors(2)
    slots = np.array([[0.0, 0.0], [0.0, 3.0]])
    errors.observe(0.0, slots, slots)
    errors.observe(1.0, slots + [[0.0, 0.0], [CAPTURE_DISTANCE, 0.0]], slots)
    assert errors.summary(0) == {'capture_time': None, 'capture_distance': CAPTURE_DISTANCE}
    assert SlotErrors(2).summary(0) is None
