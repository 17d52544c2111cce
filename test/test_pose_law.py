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
The `pose` law (math S4.3): docking, pairs, the deadlock breaker, the paper's scenario.

Head-on and antipodal pairs, and the bounds that hold by construction.
"""
from formation_control.controllers.pose import PoseController
from formation_control.controllers.pose.modes import MODES, YIELD
from formation_control.core import formations, params
from formation_control.core.metrics import goal_errors
from formation_control.core.neighbours import Neighbours
from formation_control.sim.control_loop import ControlLoop
from formation_control.sim.simulator import Simulation
import numpy as np
import pytest


def docking_grid():
    """Start poses around a goal at the origin, heading 0: 4 radii x 8 bearings x 4 headings."""
    starts = [(r * np.cos(b), r * np.sin(b), h)
              for r in (0.5, 1.5, 3.0, 6.0)
              for b in np.linspace(-np.pi, np.pi, 8, endpoint=False)
              for h in np.linspace(-np.pi, np.pi, 4, endpoint=False) + 0.3]
    return np.array(starts)


# goals 0.4 m beside the goal's heading line, ahead and behind: every docking path is an arc
BLOCKING_GOALS = np.array([[0.0, 0.0], [-2.5, 0.4], [2.5, 0.4]])


@pytest.mark.parametrize('known', [None, BLOCKING_GOALS], ids=['straight', 'arc'])
def test_a_single_robot_docks_from_every_start_of_a_grid(known):
    """
    A single robot docks from every start of a grid.

    No neighbours: 128 independent robots, vectorised; each reaches 1 cm / 1 deg and stays
    (docking along the goal's heading line, or along an arc when other goals block it).
    """
    cfg = params.validate({})
    starts = docking_grid()
    goals = np.zeros((len(starts), 3))
    loop = ControlLoop(cfg, starts)
    loop.set_goals(goals, known)
    assert np.all((loop.law.k_dock != 0.0) == (known is not None))
    since = np.full(len(starts), np.nan)
    for k in range(60 * 50):
        loop.advance(loop.control(k * cfg.period, Neighbours.empty(len(starts))))
        pos, head = goal_errors(loop.poses, goals)
        inside = (pos <= 0.01) & (head <= 1.0)
        since = np.where(inside, np.where(np.isnan(since), k * cfg.period, since), np.nan)
        assert np.all(np.abs(loop.steering) < cfg.max_steering)
    assert not np.any(np.isnan(since)), starts[np.isnan(since)]


def pair(initial, goals, duration):
    cfg = params.validate({'num_robots': 2, 'initial_poses': initial, 'formation': 'poses',
                           'formation_poses': goals, 'duration': duration})
    sim = Simulation(cfg)
    for k in range(sim.steps + 1):
        sim.step(k)
    return sim


HEAD_ON = ([-3, 0, 0, 3, 0, np.pi], [3, 0, 0, -3, 0, np.pi])
ANTIPODAL = ([-0.3, 0, 0, 0.3, 0, np.pi], [10, 0, 0, -10, 0, np.pi])


@pytest.mark.parametrize('initial, goals', [HEAD_ON, ANTIPODAL], ids=['head-on', 'antipodal'])
def test_two_robots_both_reach_their_goals_without_collision(initial, goals):
    s = pair(initial, goals, 90).summary()
    assert s['converged'], s
    start_gap = np.hypot(initial[0] - initial[3], initial[1] - initial[4])
    assert s['collisions'] == 0 and s['min_separation'] >= min(1.0, start_gap) - 1e-9


def test_two_neighbours_of_a_dense_polygon_dock_along_arcs():
    """
    Two neighbours of a dense polygon dock along arcs round each other.

    Goals 8 and 9 of the N = 32, R_f = 20 polygon: each heading line passes 0.38 m from the
    other goal, inside the 1.5 m barrier (the N = 32 failure of straight docking lines,
    reduced to two robots; robot 1 starts on its goal).
    """
    goals = formations.polygon(32, 20.0)[[8, 9]]
    sim = pair([15.0, -1.0, 0.5, *goals[1]], [*goals[0], *goals[1]], 60)
    assert np.all(sim.loop.law.k_dock != 0.0)
    s = sim.summary()
    assert s['converged'] and s['collisions'] == 0, s


def test_the_deadlock_breaker_fires_and_is_recorded():
    """
    The deadlock breaker fires and is recorded.

    Antipodal goals, tail to tail: both stop at the barrier; robot 1 (the higher id) yields
    first. (Head-on robots no longer meet: each one's goal lies on the other's heading line,
    so both dock along arcs.)
    """
    sim = pair(*ANTIPODAL, 12)
    law = sim.loop.law
    yields = [e for e in law.events if e[3] == MODES[YIELD]]
    assert yields and yields[0][1] == 1 and 1.0 < yields[0][0] < 5.0
    assert law.stats()['yields'] >= 1 and sim.summary()['yields'] >= 1


def test_the_paper_scenario_converges_within_bounds():
    sim = Simulation(params.validate({'seed': 0}))
    for k in range(sim.steps + 1):
        sim.step(k)
    s = sim.summary()
    assert s['converged'] and s['collisions'] == 0
    assert s['max_position_error'] <= 0.01 and s['max_heading_error_deg'] <= 1.0
    assert s['max_abs_v'] <= 2.0 and s['max_abs_omega'] <= 2.0 and s['max_abs_phi'] < 0.55


@pytest.mark.parametrize('seed', [7, 8])
def test_the_paper_scenario_converges_at_10_hz(seed):
    """
    The paper scenario converges at 10 Hz.

    Seeds that failed at 10 Hz while the chatter damper recovered per sample (x1.05 per 0.1 s
    instead of per 20 ms): a robot alone in STAGE crept with rho ~0.03 for 20 s.
    """
    sim = Simulation(params.validate({'seed': seed, 'rate_hz': 10.0}))
    for k in range(sim.steps + 1):
        sim.step(k)
    s = sim.summary()
    assert s['converged'] and s['collisions'] == 0, s


def test_the_chatter_damper_recovers_at_one_rate_per_second():
    laws = [PoseController(params.validate({'rate_hz': r}), 1) for r in (10.0, 50.0, 200.0)]
    per_second = [law.rho_growth ** law.cfg.rate_hz for law in laws]
    np.testing.assert_allclose(per_second, 1.05 ** 50, rtol=1e-12)
    assert laws[1].rho_growth == 1.05          # 50 Hz, the rate the law is tuned at: as before


def test_speed_lemma_every_sample_every_mode(monkeypatch):
    """
    V S <= 0 (the speed lemma, M9) in the driving frame, at every sample, in every mode.

    The speed never climbs the mode's potential plus barrier, whatever the steering and
    whatever rho and mu do.
    """
    sim = Simulation(params.validate({'seed': 3, 'duration': 30}))
    law = sim.loop.law
    original = law._step_limit
    captured = {}

    def spy(q, v, omega, s0, ctx):
        captured.update(s=s0, sign=ctx.sign)
        return original(q, v, omega, s0, ctx)
    monkeypatch.setattr(law, '_step_limit', spy)
    seen = set()
    for k in range(sim.steps + 1):
        _, _, _, u = sim.step(k)
        seen.update(law.mode.tolist())
        assert np.all(u[:, 0] * captured['sign'] * captured['s'] <= 1e-12)
    assert len(seen) >= 2
