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

"""The sampled-data loop over the robots of one process: goals arriving robot by robot."""
from formation_control.control.loop import ControlLoop
from formation_control.core import formations, params, scenario, twist
from formation_control.core.neighbours import sense
import numpy as np
import pytest

CFG = params.validate({'num_robots': 6})


def run(loop, steps, goals=None, first=0):
    for k in range(first, first + steps):
        u = loop.control(k * CFG.period, sense(loop.poses, CFG.sensing_radius, goals))
        loop.advance(u)
    return loop


@pytest.mark.parametrize('controller', ['pose', 'paper', 'chained'])
def test_goals_given_robot_by_robot_before_the_start_act_as_one_reset(controller):
    cfg = params.validate({'num_robots': 6, 'controller': controller})
    starts, goals = scenario.from_config(cfg), formations.make(cfg)
    together = ControlLoop(cfg, starts, goals)
    one_by_one = ControlLoop(cfg, starts)
    for i in (3, 0, 5, 1, 4, 2):
        one_by_one.set_goals(np.where(np.arange(6)[:, None] == i, goals, np.nan),
                             goals[:, :2], np.arange(6) == i)
    for loop in (together, one_by_one):
        for k in range(200):
            u = loop.control(k * cfg.period, sense(loop.poses, cfg.sensing_radius, goals))
            loop.advance(u)
    np.testing.assert_array_equal(together.state, one_by_one.state)


def test_a_robot_without_a_goal_holds_still_and_a_late_goal_resets_only_its_robot():
    starts, goals = scenario.from_config(CFG), formations.make(CFG)
    loop = ControlLoop(CFG, starts)
    first = np.arange(6) < 3
    loop.set_goals(np.where(first[:, None], goals, np.nan), goals[:, :2], first)
    run(loop, 150, goals)                        # 3 s: robots 0-2 drive, 3-5 wait
    np.testing.assert_array_equal(loop.poses[3:], starts[3:])
    assert np.all(np.hypot(*(loop.poses[:3, :2] - starts[:3, :2]).T) > 0.1)
    law = loop.law
    timers = law.modes.timers
    before = (law.mode.copy(), timers.t_mode.copy(), law.damper.rho.copy())
    for late in (4, 5):                          # two goals before the next sample
        loop.set_goals(np.where(np.arange(6)[:, None] == late, goals, np.nan), goals[:, :2],
                       np.arange(6) == late)
    np.testing.assert_array_equal(loop.goals[:3], goals[:3])        # kept
    np.testing.assert_array_equal(loop.goals[4:], goals[4:])
    np.testing.assert_array_equal(loop.goals[3], starts[3])         # a stand-in
    for old, new in zip(before, (law.mode, timers.t_mode, law.damper.rho)):
        np.testing.assert_array_equal(new[:4], old[:4])
    assert timers.unclocked.tolist() == [False] * 4 + [True] * 2
    run(loop, 100, goals, first=150)
    np.testing.assert_array_equal(timers.t_mode[4:], 3.0)   # timers started at their first sample
    np.testing.assert_array_equal(loop.poses[3], starts[3])
    assert np.all(np.hypot(*(loop.poses[4:, :2] - starts[4:, :2]).T) > 0.1)


@pytest.mark.parametrize('controller', ['pose', 'paper', 'chained'])
def test_two_robots_at_one_position_hold_still_instead_of_a_non_finite_input(controller):
    """Two robots at one position (s = 0, the gradient NaN) get a zero input, counted."""
    cfg = params.validate({'controller': controller, 'num_robots': 3})
    starts = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [3.0, 0.0, 0.0]])
    goals = formations.make(cfg)
    loop = ControlLoop(cfg, starts, goals)
    u = loop.control(0.0, sense(loop.poses, cfg.sensing_radius, goals))
    assert np.all(np.isfinite(u))
    np.testing.assert_array_equal(loop.nonfinite, [True, True, False])
    np.testing.assert_array_equal(u[:2], 0.0)
    assert np.any(u[2] != 0.0) and loop.nonfinite_count.sum() == 2
    loop.advance(u)
    assert np.all(np.isfinite(loop.state))


class Recorder:
    """A law that asks every robot for (speed, omega) and records what it hears."""

    unreachable = {}

    def __init__(self, omega, speed=0.0):
        self.omega, self.speed, self.heard = omega, speed, None

    def reset(self, *_):
        pass

    def __call__(self, t, q, goals, nbrs):
        return np.column_stack([np.full(len(q), self.speed), np.full(len(q), self.omega)])

    def applied(self, t, u, speed=None):
        self.heard = u.copy()


def test_a_creeping_car_is_at_rest_for_the_law():
    """
    Behind a twist a car asked to steer at rest creeps at CREEP, but the law hears V = 0.

    Fed the creep speed, the law's rest test (|V| < rest_speed = CREEP) never held: the car
    stayed in its mode creeping away from its goal.
    """
    cfg = params.validate({'num_robots': 2, 'plant': 'external'})
    loop = ControlLoop(cfg, np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]),
                       np.array([[1.0, 1.0, 0.0], [5.0, 1.0, 0.0]]))
    loop.law = Recorder(omega=1.0)
    u = loop.control(0.0, sense(loop.poses, cfg.sensing_radius))
    np.testing.assert_array_equal(u[:, 0], twist.CREEP)
    np.testing.assert_array_equal(loop.law.heard, [[0.0, 1.0], [0.0, 1.0]])


def test_a_negligible_steering_rate_does_not_make_a_car_creep():
    """A steering rate below twist.STEER at rest (1e-8 rad/s seen in YIELD) sends V = 0."""
    cfg = params.validate({'num_robots': 2, 'plant': 'external'})
    loop = ControlLoop(cfg, np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]),
                       np.array([[1.0, 1.0, 0.0], [5.0, 1.0, 0.0]]))
    loop.law = Recorder(omega=1e-8)
    u = loop.control(0.0, sense(loop.poses, cfg.sensing_radius))
    np.testing.assert_array_equal(u, [[0.0, 1e-8], [0.0, 1e-8]])


def test_racecars_behind_twists_dock_where_creeping_kept_one_from_its_goal():
    """
    The issue's racecar (d = 0.325 m, phi_max = 0.8) behind twists, in-process, seed 9.

    Robot 1 waited in YIELD asking a steering rate of ~1e-8 rad/s, so it crept backwards
    at 1 cm/s from 2.8 s to the end and the team never converged.
    """
    from formation_control.sim.simulator import Simulation
    cfg = params.validate({'plant': 'external', 'wheelbase': 0.325, 'max_steering': 0.8,
                           'seed': 9, 'duration': 30.0})
    sim = Simulation(cfg)
    for k in range(sim.steps):
        sim.step(k)
    summary = sim.summary()
    assert summary['converged'], summary


def test_the_law_hears_the_speed_the_safety_filter_let_through():
    """Two robots head on, 0.3 m apart: the filter cuts V = 2 and the law hears the cut V."""
    cfg = params.validate({'num_robots': 2})
    loop = ControlLoop(cfg, np.array([[0.0, 0.0, 0.0], [0.3, 0.0, np.pi]]),
                       np.array([[5.0, 0.0, 0.0], [-5.0, 0.0, np.pi]]))
    loop.law = Recorder(omega=0.0, speed=2.0)
    u = loop.control(0.0, sense(loop.poses, cfg.sensing_radius))
    assert np.all(u[:, 0] < 2.0)                        # cut
    np.testing.assert_array_equal(loop.law.heard, u)
