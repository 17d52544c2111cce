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

"""STAGE along the shortest car path (M18): its stretches, their frame, the law with it."""
from formation_control.controllers.pose import tracking
from formation_control.controllers.pose.modes import DOCK, MODES
from formation_control.core import params
from formation_control.core.reeds_shepp import drive, shortest_length
from formation_control.sim.simulator import Simulation
import numpy as np
import pytest

RADIUS = params.validate({}).turning_radius
GOAL = np.array([0.0, 10.0, 0.0])


def test_the_stretches_run_from_the_pose_to_the_goal_and_alternate_in_direction():
    pose = np.array([0.0, 0.0, -1.5])
    stretches = tracking.plan(pose, GOAL, 0.0, -1.0, 4.5, RADIUS)
    ends = [drive(seg[-1, :3], seg[-1, 3], seg[-1, 4]) for seg, _ in stretches]
    np.testing.assert_allclose(stretches[0][0][0, :3], pose, atol=1e-12)
    np.testing.assert_allclose(ends[-1], GOAL, atol=1e-9)
    directions = [d for _, d in stretches]
    assert all(a != b for a, b in zip(directions, directions[1:]))
    assert directions[-1] == -1.0                         # the docking direction sigma
    for seg, d in stretches:
        assert np.all(np.sign(seg[:, 4]) == d)
    # the Reeds-Shepp part at r_p = 1.5 r to the join 4.5 m before the goal, then the 4.5 m
    join = np.array([4.5, 10.0, 0.0])                     # reverse docking: ahead of the goal
    total = sum(tracking.length(seg) for seg, _ in stretches)
    assert total == pytest.approx(shortest_length(pose, join, 1.5 * RADIUS)[0] + 4.5)


def test_the_frame_on_an_arc_and_on_a_line():
    """Closed forms: the arc of radius 2 from the origin (centre (0, 2)), then a 3 m line."""
    arc_end = drive(np.zeros(3), 0.5, 2.0 * np.pi)            # half a turn: (0, 4), heading pi
    segments = tracking.pad([np.array([[0.0, 0.0, 0.0, 0.5, 2.0 * np.pi],
                                       [*arc_end, 0.0, 3.0]])])
    total = 2.0 * np.pi + 3.0
    # 0.3 m outside the arc, half of the way round: at (2.3, 2), heading pi / 2 + 0.1
    s, y, dth, k = tracking.frame(segments, np.array([[2.3, 2.0, np.pi / 2 + 0.1]]))
    assert s[0] == pytest.approx(np.pi - total) and y[0] == pytest.approx(-0.3)
    assert dth[0] == pytest.approx(0.1) and k[0] == 0.5
    # on the line, 1 m along, 0.2 m to its left (south of y = 4 when heading west)
    s, y, dth, k = tracking.frame(segments, np.array([[-1.0, 3.8, np.pi]]))
    assert s[0] == pytest.approx(-2.0) and y[0] == pytest.approx(0.2) and k[0] == 0.0
    # past the end the line runs on: s > 0
    s, *_ = tracking.frame(segments, np.array([[-4.0, 4.0, np.pi]]))
    assert s[0] == pytest.approx(1.0)


def test_the_frame_follow_found_is_taken_again_only_at_its_pose_and_on_its_stretches():
    tracker = tracking.StretchTracker(1, RADIUS)
    path = (np.array([GOAL]), np.zeros(1), -np.ones(1), np.full(1, 4.5))   # as in the law
    start = np.array([[0.0, 0.0, -1.5, 0.0]])
    tracker.follow(start, np.ones(1, dtype=bool), np.ones(1, dtype=bool), *path)
    first = tracker.segments
    beside = start + [[0.1, -0.2, 0.05, 0.0]]
    tracker.follow(beside, np.zeros(1, dtype=bool), np.ones(1, dtype=bool), *path)
    assert tracker.segments is first                  # still on its first stretch
    for q in (beside, beside.copy() + [[0.3, 0.0, 0.0, 0.0]]):
        assert tracker.frame_at(q) == pytest.approx(tracking.frame(first, q))
    end = drive(first[0, -1, :3], first[0, -1, 3], first[0, -1, 4])       # the stretch's end
    at_end = np.array([[*end, 0.0]])
    tracker.follow(at_end, np.zeros(1, dtype=bool), np.ones(1, dtype=bool), *path)
    assert tracker.segments is not first              # it moved on to the next stretch
    assert tracker.frame_at(at_end) == pytest.approx(tracking.frame(tracker.segments, at_end))


def test_the_paper_scenario_drives_near_its_shortest_car_paths():
    """
    Paper seed 0 along planned paths: within 2x its t_conv bound, 1.3x its shortest paths.

    Measured: t_conv 11.4 s (1.85x the bound), path efficiency 1.23. With the tracked
    stretches' gain lam_t as DOCK's lam_d (M18) the start crowd traded places along the
    barrier first: 18.5 s (3.0x), 1.41.
    """
    sim = Simulation(params.validate({'seed': 0, 'duration': 13.0,
                                      'stage_path': 'reeds_shepp'}))
    for k in range(sim.steps + 1):
        sim.step(k)
    s = sim.summary()
    assert s['converged'] and s['collisions'] == 0, s
    assert s['t_conv'] <= 2.0 * s['t_conv_lower_bound'], s
    assert s['path_efficiency']['mean'] <= 1.3, s
    assert s['max_abs_phi'] < sim.cfg.max_steering


def test_dock_starts_only_on_the_last_stretch_the_docking_path():
    """
    A robot tracking its path enters DOCK only once no stretch follows the one it tracks.

    Read after each step from the law's mode-switch events and its tracking state.
    """
    sim = Simulation(params.validate({'seed': 1, 'duration': 30, 'stage_path': 'reeds_shepp'}))
    law = sim.loop.law
    docked = []
    for k in range(sim.steps + 1):
        sim.step(k)
        for _, rid, _, new in law.events:
            if new == MODES[DOCK]:
                docked.append(bool(law.stretches.on_last[rid]))
        law.events.clear()
    assert docked and all(docked)


def test_a_robot_alone_drives_its_plan_through_the_cusps_without_planning_again():
    """
    Alone (no neighbour in range), each robot plans its path once and drives it cusp by cusp.

    Each drives at most 1.25x its planned length (measured: 1.16x at most). Planning again
    at every cusp, from where the robot stopped, gave a new wiggle each time: robots 0, 4 and
    6 planned 12-13 times and drove 1.5x their plan. On average they drive at most 1.25x
    their shortest car path (1.17x); without the steering readiness nu (M9) they left each
    cusp one wheel-turn's run off their stretch and missed DOCK's funnel (1.36x).
    """
    cfg = params.validate({'seed': 0, 'duration': 20, 'sensing_radius': 0.01,
                           'safety_filter': 'off', 'stage_path': 'reeds_shepp'})
    sim = Simulation(cfg)
    law = sim.loop.law
    start = sim.loop.poses.copy()
    planned = [sum(tracking.length(segments) for segments, _ in
                   tracking.plan(start[i, :3], sim.goals[i], law.docking.k_dock[i],
                                 law.docking.sigma[i],
                                 law.gains.join_distance, cfg.turning_radius))
               for i in range(cfg.num_robots)]
    driven, last = np.zeros(cfg.num_robots), start[:, :2]
    for k in range(sim.steps + 1):
        sim.step(k)
        driven += np.hypot(*(sim.loop.poses[:, :2] - last).T)
        last = sim.loop.poses[:, :2].copy()
    assert sim.summary()['converged']
    assert law.stretches.plans.tolist() == [1] * cfg.num_robots    # the law's own count
    assert np.all(driven <= 1.25 * np.array(planned)), driven / planned
    shortest = shortest_length(start[:, :3], sim.goals, cfg.turning_radius)
    assert np.mean(driven / shortest) <= 1.25, driven / shortest


def test_on_a_path_the_speed_waits_for_the_wheels():
    """The readiness nu (M9): 1 with the wheels at phi_d, to its floor linearly at phi_max."""
    law = Simulation(params.validate({'stage_path': 'reeds_shepp'})).loop.law
    phi_max = law.cfg.max_steering
    phi = np.array([0.2, 0.2, 0.2, -0.5, 0.5])
    phi_d = phi + np.array([0.0, 0.25, -0.5, 1.0, -2.0]) * phi_max
    np.testing.assert_allclose(law._readiness(phi_d, phi),
                               [1.0, 0.75, 0.5, law.gains.ready_floor, law.gains.ready_floor])
