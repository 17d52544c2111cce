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


"""The plants' parts free of ROS (control/plant.py): the held input and the odometry estimate."""
from formation_control.control.loop import ControlLoop
from formation_control.control.plant import HeldInput, OdometryEstimate
from formation_control.core import params
import numpy as np
import pytest

MS = 1_000_000      # ns


def test_a_tick_later_than_the_hold_horizon_is_counted_late():
    """Ticks at 0, 20, 100, 120 ms with H = 60 ms: intervals 0, 20, 80, 20 ms; one late."""
    held = HeldInput(0.06)
    intervals = [held.interval(t * MS) for t in (0, 20, 100, 120)]
    assert intervals == pytest.approx([0.0, 0.02, 0.08, 0.02], abs=1e-12)
    assert held.late == 1 and held.longest == pytest.approx(0.08)


def test_odometry_is_taken_whole_first_then_blended_and_each_message_once():
    """
    odom_blend 0.5 (M1b): the first odometry is the pose; the next pulls it half-way.

    A message already blended in is not blended again at the next sample, and a robot whose
    odometry never came keeps its state.
    """
    cfg = params.validate({'num_robots': 2, 'plant': 'external', 'odom_blend': 0.5})
    loop = ControlLoop(cfg, [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    estimate, still = OdometryEstimate(2, cfg.odom_blend), np.zeros(2, dtype=bool)
    current = np.array([True, False])
    estimate.heard(0, (1.0, 0.0, 0.0), 0.3)
    estimate.sample(loop, 0, current, still)
    np.testing.assert_allclose(loop.state[0, [0, 1, 2, 4]], [1.0, 0.0, 0.0, 0.3])
    estimate.heard(0, (2.0, 0.0, 0.0), None)          # no speed in it: the last is kept
    estimate.sample(loop, 20 * MS, current, still)
    np.testing.assert_allclose(loop.state[0, [0, 4]], [1.5, 0.3])
    estimate.sample(loop, 40 * MS, current, still)
    np.testing.assert_allclose(loop.state[0, 0], 1.5)
    np.testing.assert_array_equal(loop.state[1, :3], [5.0, 0.0, 0.0])
    assert estimate.known.tolist() == [True, False]


def test_a_silent_robots_command_is_zero_and_the_steering_is_the_one_reached():
    """command(): zero for a robot whose odometry is not current; phi moves at most c T."""
    cfg = params.validate({'num_robots': 2, 'plant': 'external'})
    loop = ControlLoop(cfg, [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    estimate = OdometryEstimate(2, cfg.odom_blend)
    v, w_z = estimate.command(loop, np.array([[1.0, 2.0], [1.0, 2.0]]), np.array([True, False]))
    assert v.tolist() == [1.0, 0.0] and w_z[1] == 0.0
    assert loop.state[0, 3] == pytest.approx(2.0 * cfg.period)       # omega T of steering
    assert w_z[0] == pytest.approx(np.tan(loop.state[0, 3]) / cfg.wheelbase)
