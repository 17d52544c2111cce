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

"""An intruder: its path, how the team senses it, the filter's whole-gap bound (M13i)."""
import math

from formation_control.controllers.safety_filter import SafetyFilter
from formation_control.core import params
from formation_control.core.dynamics import bicycle_flow
from formation_control.core.intruder import Path
from formation_control.core.neighbours import sense
from formation_control.sim import simulator
import numpy as np
import pytest

SLOW = params.validate({'rate_hz': 5.0, 'num_robots': 2})


def test_a_straight_path_and_a_circle_in_closed_form():
    line = Path.of([1.0, 2.0, math.pi / 2, 1.5])
    assert line.pose(2.0) == pytest.approx((1.0, 5.0, math.pi / 2))
    circle = Path.of([0.0, 0.0, 0.0, 1.0, -2.0])                 # to the right
    assert circle.pose(2 * math.pi)[:2] == pytest.approx((0.0, -4.0), abs=1e-12)  # half
    assert circle.pose(4 * math.pi)[:2] == pytest.approx((0.0, 0.0), abs=1e-12)
    steps = np.array([circle.pose(t)[:2] for t in np.linspace(0.0, 1.0, 1001)])
    assert np.sum(np.hypot(*np.diff(steps, axis=0).T)) == pytest.approx(1.0, rel=1e-6)


@pytest.mark.parametrize('value', [[0, 0, 0], [0, 0, 0, -1], [0, 0, 0, 1, 0]])
def test_a_bad_path_is_refused_naming_the_parameter(value):
    with pytest.raises(params.ConfigError, match="parameter 'intruder'"):
        params.validate({'intruder': value})


def test_every_robot_senses_the_intruder_within_r_and_it_senses_nothing():
    poses = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    goals = np.array([[1.0, 0.0], [6.0, 0.0]])
    nb = sense(poses, 2.0, goals, np.array([[1.0, 1.0, 0.0]]))
    assert nb.pos.shape[0] == 2
    assert nb.ids[0][nb.mask[0]].tolist() == [2] and not nb.mask[1].any()
    assert np.isinf(nb.s_goal[0][nb.mask[0]]).all()


def test_the_filter_leaves_the_intruder_the_whole_gap_it_may_advance_on():
    """
    Check (M13i): robot 0 drives at an intruder 1.2 m ahead and closes alone.

    By at most the gap beyond m and c H: twice the share of a cooperative neighbour.
    """
    q = np.array([[0.0, 0.0, 0.0, 0.0], [9.0, 9.0, 0.0, 0.0]])
    nb = sense(q, SLOW.sensing_radius, np.zeros((2, 2)), np.array([[1.2, 0.0, np.pi]]))
    u = SafetyFilter(SLOW)(q, np.array([[2.0, 0.0], [0.0, 0.0]]), nb)
    gap = 1.2 - SLOW.safety_margin - SLOW.gain_c * SLOW.hold_horizon
    assert u[0, 0] == pytest.approx(gap / SLOW.hold_horizon)
    end = bicycle_flow(q, u, SLOW.hold_horizon, SLOW.integration_step, SLOW.wheelbase,
                       SLOW.max_steering)
    assert 1.2 - end[0, 0] >= SLOW.safety_margin + SLOW.gain_c * SLOW.hold_horizon - 1e-9


def test_an_intruder_through_the_centre_in_the_paper_scenario_touches_no_one():
    cfg = params.validate({'intruder': [-10.0, 0.0, 0.0, 1.0], 'duration': 60.0})
    summary = simulator.run(cfg)
    assert summary['intruder_contacts'] == 0 and summary['collisions'] == 0
    assert summary['min_intruder_distance'] is not None and summary['converged']


def test_a_robot_damped_by_rocking_in_the_crowd_still_flees_an_intruder():
    """
    Paper seed 82: robot 1 rocks by a neighbour until rho ~ 2e-3 as the intruder comes.

    With the damper on it crawled at 2-5 cm/s and the intruder ran into it from behind at
    10.6 s (0.08 m); an intruder within the barrier's reach lifts the damper.
    """
    cfg = params.validate({'seed': 82, 'intruder': [-10.0, 0.0, 0.0, 1.0], 'duration': 11.0})
    summary = simulator.run(cfg, plots=False)
    assert summary['intruder_contacts'] == 0 and summary['min_intruder_distance'] > 0.5


@pytest.mark.ros
def test_an_agent_senses_the_intruder_topic_and_keeps_off_it(ros_env):
    """An intruder standing on robot 0's way (intruders:=1): robot 0 never runs into it."""
    from geometry_msgs.msg import Pose2D
    from ros_harness import agent, Probe, stop
    probe = Probe(ros_env)
    try:
        probe.record('/robot_0/pose')
        proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0], intruders=1)
        intruder = probe.publisher('/intruder_0/pose')
        try:
            assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20)
            probe.publisher('/robot_0/goal', latched=True).publish(Pose2D(x=8.0, y=0.0))

            def driven():
                intruder.publish(Pose2D(x=3.0, y=0.0, theta=np.pi / 2))
                return probe.messages('/robot_0/pose')[-1][1].x > 6.0
            probe.wait_for(driven, 15)
        finally:
            stop(proc)
        xy = np.array([[m.x, m.y] for _, m in probe.messages('/robot_0/pose')])
    finally:
        probe.close()
    assert xy[:, 0].max() > 1.0                                  # it drove
    assert np.hypot(xy[:, 0] - 3.0, xy[:, 1]).min() > 0.15       # never onto the intruder
