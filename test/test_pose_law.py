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
from formation_control.control.loop import ControlLoop
from formation_control.controllers import polar
from formation_control.controllers.pose import gains, PoseController
from formation_control.controllers.pose import step_limit
from formation_control.controllers.pose.geometry import SampleGeometry
from formation_control.controllers.pose.mode_potential import steering_rate
from formation_control.controllers.pose.modes import DOCK, free_direction, MODES, STAGE, YIELD
from formation_control.core import formations, occupancy_map, params, potentials
from formation_control.core.dynamics import bicycle_flow
from formation_control.core.metrics import goal_errors
from formation_control.core.neighbours import Neighbours, sense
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


# another car and barrier: the law's manoeuvre lengths follow the turning radius (gains.for_car)
LONG_CAR = {'wheelbase': 1.5, 'bump_a': 1.0, 'bump_b': 2.5, 'sensing_radius': 3.0}
SHORT_CAR = {'wheelbase': 0.5, 'bump_a': 0.6, 'bump_b': 1.0, 'sensing_radius': 1.5}


@pytest.mark.parametrize('known, car, scale, duration', [
    (None, {}, 1.0, 60), (BLOCKING_GOALS, {}, 1.0, 60), (None, LONG_CAR, 1.5, 90)],
    ids=['straight', 'arc', 'longer car'])
def test_a_single_robot_docks_from_every_start_of_a_grid(known, car, scale, duration):
    """
    A single robot docks from every start of a grid.

    No neighbours: 128 independent robots, vectorised; each reaches 1 cm / 1 deg and stays
    (docking along the goal's heading line, or along an arc when other goals block it); a
    longer car (turning radius 2.4 m) with a wider barrier from a grid 1.5 times as wide.
    """
    cfg = params.validate(car)
    starts = docking_grid() * np.array([scale, scale, 1.0])
    goals = np.zeros((len(starts), 3))
    loop = ControlLoop(cfg, starts)
    loop.set_goals(goals, known)
    assert np.all((loop.law.docking.k_dock != 0.0) == (known is not None))
    since = np.full(len(starts), np.nan)
    for k in range(duration * 50):
        loop.advance(loop.control(k * cfg.period, Neighbours.empty(len(starts))))
        pos, head = goal_errors(loop.poses, goals)
        inside = (pos <= 0.01) & (head <= 1.0)
        since = np.where(inside, np.where(np.isnan(since), k * cfg.period, since), np.nan)
        assert np.all(np.abs(loop.steering) < cfg.max_steering)
    assert not np.any(np.isnan(since)), starts[np.isnan(since)]


def test_the_gains_follow_the_car_and_the_barrier():
    reference = gains.for_car(params.validate({}))
    assert reference == gains.GAINS
    long_car = gains.for_car(params.validate(LONG_CAR))
    scale = 1.5                                         # the turning radius is 1.5 times as long
    assert long_car.staging_distance == pytest.approx(scale * gains.GAINS.staging_distance)
    assert long_car.kappa_max == pytest.approx(gains.GAINS.kappa_max / scale)
    assert long_car.near == 2.5 and long_car.right_hand_radii == (2.25, 3.0)


def test_a_short_car_with_a_narrow_barrier_converges_on_the_paper_scenario():
    """With the reference car's manoeuvre lengths this car and seed deadlock (9 of 10 seeds)."""
    s = simulate({**SHORT_CAR, 'seed': 1}).summary()
    assert s['converged'] and s['collisions'] == 0, s


def simulate(values):
    """Return the finished Simulation of the configuration ``values``."""
    sim = Simulation(params.validate(values))
    for k in range(sim.steps + 1):
        sim.step(k)
    return sim


def pair(initial, goals, duration):
    return simulate({'num_robots': 2, 'initial_poses': initial, 'formation': 'poses',
                     'formation_poses': goals, 'duration': duration})


BOX = '[[0.45, 0.15], [0.45, -0.15], [-0.15, -0.15], [-0.15, 0.15]]'    # a 0.6 x 0.3 m body
HEAD_ON = ([-3, 0, 0, 3, 0, np.pi], [3, 0, 0, -3, 0, np.pi])
ANTIPODAL = ([-0.3, 0, 0, 0.3, 0, np.pi], [10, 0, 0, -10, 0, np.pi])


@pytest.mark.parametrize('initial, goals, closest', [(*HEAD_ON, 1.0), (*ANTIPODAL, 0.3)],
                         ids=['head-on', 'antipodal'])
def test_two_robots_both_reach_their_goals_without_collision(initial, goals, closest):
    """
    Head-on 6 m apart they keep 1 m; antipodal, 0.6 m apart, they close to 0.37 m and pass.

    Antipodal, each one's shortest car path runs through the other: the pair closes until
    the barrier's push balances the tracked stretch's pull (lam_t, math M18); the speed
    lemma alone bounds it at 0.17 m (the barrier cannot exceed the starting lam_t s^2 / 2).
    With DOCK's gain lam_d on the stretches instead they keep their 0.6 m.
    """
    s = pair(initial, goals, 90).summary()
    assert s['converged'], s
    assert s['collisions'] == 0 and s['min_separation'] >= closest, s


def test_two_neighbours_of_a_dense_polygon_dock_along_arcs():
    """
    Two neighbours of a dense polygon dock along arcs round each other.

    Goals 8 and 9 of the N = 32, R_f = 20 polygon: each heading line passes 0.38 m from the
    other goal, inside the 1.5 m barrier (the N = 32 failure of straight docking lines,
    reduced to two robots; robot 1 starts on its goal).
    """
    goals = formations.polygon(32, 20.0)[[8, 9]]
    sim = pair([15.0, -1.0, 0.5, *goals[1]], [*goals[0], *goals[1]], 60)
    assert np.all(sim.loop.law.docking.k_dock != 0.0)
    s = sim.summary()
    assert s['converged'] and s['collisions'] == 0, s


def test_in_a_batch_a_robot_plans_round_its_own_teams_goals_only():
    """Two teams of two (team_size=2): team 1's goal on robot 0's docking line does not bend it."""
    cfg = params.validate({'num_robots': 2})
    goals = np.array([[0.0, 0.0, 0.0], [0.0, 9.0, 0.0], [-2.0, 0.3, 0.0], [0.0, 9.0, 0.0]])
    q = np.array([[-8.0, 0.0, 0.0, 0.0], [-8.0, 9.0, 0.0, 0.0],
                  [-8.0, 5.0, 0.0, 0.0], [-8.0, 9.0, 0.0, 0.0]])
    teams = PoseController(cfg, 4, ids=[0, 1, 0, 1], team_size=2)
    teams.reset(q, goals)
    one_team = PoseController(cfg, 4)
    one_team.reset(q, goals)
    assert teams.docking.k_dock[0] == 0.0 and one_team.docking.k_dock[0] != 0.0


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


def test_a_robot_on_a_neighbours_heading_line_yields_off_it_not_along_it():
    q = np.zeros((4, 4))
    # the neighbour at (-1, 0); heading 0: the robot stands on its line, ahead, just left
    # of it; heading pi / 2: the robot is off its line; heading 0 exactly on it; heading pi,
    # robot behind it (backing towards it), just right of the line
    nbr_theta = [0.0, np.pi / 2, 0.0, np.pi]
    q[:, 1] = [0.2, 0.0, 0.0, 0.2]
    nbrs = Neighbours(np.tile([[-1.0, 0.0]], (4, 1, 1)), np.array(nbr_theta)[:, None],
                      np.full((4, 1), np.inf), np.zeros((4, 1), dtype=int),
                      np.ones((4, 1), dtype=bool), np.zeros((4, 1)), np.full((4, 1), np.inf))
    away = q[:, :2] - [-1.0, 0.0]                  # the unit vectors from the neighbour
    away /= np.hypot(away[:, 0], away[:, 1])[:, None]
    fleeing = np.arctan2(away[1, 1], away[1, 0])
    np.testing.assert_allclose(free_direction(q, nbrs, nbrs, 1.5),
                               [np.pi / 2, fleeing, np.pi / 2, np.pi / 2], atol=1e-12)
    # STAGE along planned paths: on the line half square (+y), half away from it
    off_line = np.arctan2(away[:, 1] + 1.0, away[:, 0])
    np.testing.assert_allclose(free_direction(q, nbrs, nbrs, 1.5, step_away=True),
                               [off_line[0], fleeing, np.pi / 4, off_line[3]], atol=1e-12)


def test_a_head_on_pair_passes():
    """
    Seed 278: robots 1 and 5 (goals across the centre) met head on at ~20 s.

    Robot 5 yielded away from robot 1, i.e. along robot 1's way, and robot 1 followed it:
    they met again at every yield, and were 8-11 m from their goals at 60 s. Stepping off
    robot 1's line, robot 5 lets it pass. (Seen with STAGE by the polar law.)
    """
    sim = simulate({'seed': 278, 'duration': 40.0, 'stage_path': 'polar'})
    s = sim.summary()
    assert any(e[1] == 5 and e[3] == MODES[YIELD] for e in sim.loop.law.events)
    assert s['converged'] and s['collisions'] == 0, s


def test_a_lone_robot_stalled_far_from_its_staging_pose_takes_an_arc_and_arrives():
    """
    Seed 861: robot 5, no neighbour within R, crept at 1-3 cm/s from 10 to 50 s.

    Its polar speed function sat at S ~ 0 5.6 m from the staging pose (heading error 64
    deg), and nothing but a neighbour could make it yield; now a stall alone is a yield.
    (The polar law of STAGE stalls so; along a planned path a lone robot does not.)
    """
    sim = Simulation(params.validate({'seed': 861, 'duration': 27.0, 'stage_path': 'polar'}))
    stalled_alone = []
    for k in range(sim.steps + 1):
        before = sim.loop.law.mode[5]
        sim.step(k)
        if before == STAGE and sim.loop.law.mode[5] == YIELD:
            d = np.hypot(*(sim.loop.poses[:, :2] - sim.loop.poses[5, :2]).T)
            stalled_alone.append(np.sort(d)[1] > sim.cfg.sensing_radius)
    assert stalled_alone and all(stalled_alone)
    assert sim.summary()['converged']


def test_a_robot_that_rocks_to_and_fro_on_the_spot_counts_as_stuck():
    """
    The creep clock: fast at times but within creep_distance for creep_s: stuck all the same.

    A robot that rocks at |V| = 0.15 (above stuck_speed) round one point is stuck once
    creep_s + stuck_s have passed; one that drives off at that speed is not, nor is one
    that swings wider than creep_distance, nor the rocking one without the creep clock (the
    polar STAGE without a map: the speed clock alone decides); a new mode starts the clock
    again.
    """
    law = PoseController(params.validate({'num_robots': 3}), 3)
    g, period, timers = law.gains, law.cfg.period, law.modes.timers
    assert g.stuck_speed < 0.15 and 0.15 * period < g.creep_distance
    q = np.zeros((3, 4))
    timers.begin(0.0, q)
    stuck_for = []
    for k in range(1, int((g.creep_s + 2.0 * g.stuck_s) / period)):
        t = k * period
        q[0, 0] = 0.05 * np.sin(2.0 * np.pi * t)      # to and fro by 5 cm, once per second
        q[1, 0] = 0.15 * t                              # away at 0.15 m/s
        q[2, 0] = 1.2 * g.creep_distance * np.sin(2.0 * np.pi * t)    # wider than creeping
        law.applied(t, np.full((3, 2), 0.15))
        stuck_for.append(timers.stuck_for(t, q, True))
    stuck_for = np.array(stuck_for)
    assert stuck_for[-1, 0] > g.stuck_s and np.all(stuck_for[:, 1:] <= 0.0)
    assert timers.stuck_for(t, q, False)[0] <= 0.0
    first = np.argmax(stuck_for[:, 0] > g.stuck_s) * period + period
    assert first == pytest.approx(g.creep_s + g.stuck_s, abs=2 * period)
    law.modes.enter(np.array([True, False, False]), YIELD, t)
    assert timers.stuck_for(t + period, q, True)[0] < g.stuck_s


def test_a_robot_with_priority_that_rocks_against_a_neighbour_yields_in_open_space():
    """
    N = 16 at 10 Hz, seed 28, STAGE along the shortest car path: robot 0 rocks by 5 s.

    Robot 0 has the lowest id, so no neighbour is one it must give way to, and |V| is
    above stuck_speed at times. With the creep clock for robots by an obstacle only it never
    counts as stuck and the team converges at 21.4 s; with the clock for every robot along
    planned paths, robot 0 yields at 6.8 s and the team converges by 19.4 s. (Paper seed
    205, this test's first case, rocked so until the tracked stretches' own gain lam_t.)
    """
    sim = simulate({'seed': 28, 'duration': 20.0, 'stage_path': 'reeds_shepp',
                    'num_robots': 16, 'formation_radius': 10.0, 'init_radius': 1.41421356,
                    'rate_hz': 10.0})
    s = sim.summary()
    assert any(e[1] == 0 and e[3] == MODES[YIELD] for e in sim.loop.law.events)
    assert s['converged'] and s['collisions'] == 0, s


def test_a_robot_rocking_at_a_pillars_barrier_edge_yields_and_arrives():
    """
    Pillars seed 93, STAGE along routes: robot 0, alone by a pillar, rocked at S ~ 0.

    Its |V| reached 0.15 at times, and the speed clock alone never ran out: it was still
    there at 90 s, never having switched mode; with the creep clock it yields and the team
    converges by 31 s.
    """
    sim = simulate({'seed': 93, 'duration': 32.0, 'map': 'config/maps/pillars.yaml',
                    'stage_path': 'polar'})
    s = sim.summary()
    assert any(e[1] == 0 and e[3] == MODES[YIELD] for e in sim.loop.law.events)
    assert s['converged'] and s['collisions'] == 0 and s['obstacle_contacts'] == 0, s


def test_with_a_map_a_robot_out_of_every_obstacles_reach_that_rocks_yields_too():
    """
    Pillars seed 37, STAGE along routes: robot 0 stood 2.3 m from the north-east pillar.

    With the creep clock for robots by an obstacle only it rocked there with |V| above
    stuck_speed at times, never switched mode, and the team had not converged at 90 s; with
    the clock for every robot of a law with a map, robot 6 yields at 5 s while out of every
    obstacle's reach and before its speed clock runs out, and the team converges by 39 s.
    """
    sim = Simulation(params.validate({'seed': 37, 'duration': 39.0, 'stage_path': 'polar',
                                      'map': 'config/maps/pillars.yaml'}))
    law = sim.loop.law
    crept_out_of_reach = []
    for k in range(sim.steps + 1):
        before, fast_at = law.mode.copy(), law.modes.timers.fast_at.copy()
        t = sim.step(k)[0]
        for i in np.flatnonzero((before != YIELD) & (law.mode == YIELD)):
            clearance = law.obstacles.clearance(sim.loop.poses[i:i + 1, :2])[0]
            if clearance > law.gains.near and t - fast_at[i] < law.gains.stuck_s:
                crept_out_of_reach.append(int(i))
    s = sim.summary()
    assert crept_out_of_reach
    assert s['converged'] and s['collisions'] == 0 and s['obstacle_contacts'] == 0, s


def test_the_paper_scenario_converges_within_bounds():
    sim = simulate({'seed': 0})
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
    s = simulate({'seed': seed, 'rate_hz': 10.0}).summary()
    assert s['converged'] and s['collisions'] == 0, s


@pytest.mark.parametrize('rate', [5.0, 10.0, 50.0])
def test_a_held_steering_input_never_overshoots_phi_d(rate):
    """|phi| < phi_max for any hold up to H: phi + omega t stays between phi and phi_d."""
    cfg = params.validate({'rate_hz': rate})
    horizon, limit = cfg.hold_horizon, cfg.max_steering
    rng = np.random.default_rng(int(rate))
    phi = rng.uniform(-limit, limit, 4000) * (1.0 - 1e-9)
    phi_d = limit * np.tanh(rng.normal(0.0, 2.0, 4000))
    omega = steering_rate(phi_d, phi, cfg.gain_c, gains.PoseGains.k_phi, horizon)
    assert np.all(np.abs(omega) <= cfg.gain_c)
    for t in np.linspace(0.0, horizon, 7):
        held = phi + omega * t
        assert np.all((held - phi) * (held - phi_d) <= 1e-15)      # between phi and phi_d
        assert np.all(np.abs(held) < limit)
    uncut = cfg.gain_c * np.tanh(gains.PoseGains.k_phi * (phi_d - phi))
    if cfg.gain_c * gains.PoseGains.k_phi * horizon <= 1.0:
        np.testing.assert_array_equal(omega, uncut)                # the cut never acts
    else:
        past = (phi + uncut * horizon - phi_d) * np.sign(phi_d - phi)
        assert np.any(past > 1e-3)                                  # uncut, it would overshoot


def test_the_chatter_damper_recovers_at_one_rate_per_second():
    laws = [PoseController(params.validate({'rate_hz': r}), 1) for r in (10.0, 50.0, 200.0)]
    per_second = [law.damper.growth ** law.cfg.rate_hz for law in laws]
    np.testing.assert_allclose(per_second, 1.05 ** 50, rtol=1e-12)
    assert laws[1].damper.growth == 1.05          # 50 Hz, the rate the law is tuned at: as before


def mode_potential(law, potential, q):
    """
    Phi_m of each robot: its mode's goal potential plus its barrier, neighbours frozen (M9).

    Polar modes: lam e^2/2 + (alpha^2 + hh vth^2)/2 toward the mode's target; DOCK, BACKUP:
    lam_d (s - x*)^2/2 along the path, STAGE along a stretch of the shortest car path
    lam_t s^2/2 (M18); plus sum_j h/s_ij^2 and the obstacle term.
    """
    g = polar.polar(q, potential.polar_target, potential.polar_sigma)
    to_target = 0.5 * (polar.LAM * g.e ** 2 + g.alpha ** 2 + polar.HH * g.vth ** 2)
    along = potential.paths.frame(q)[0]
    lam = np.where(potential.paths.tracked, law.gains.lam_track, law.gains.lam_dock)
    to_line = 0.5 * lam * (along - potential.x_star) ** 2
    body = law.cfg.body
    nbrs = potential.nbrs
    centre, nbr_centre, cover = q[:, :2], nbrs.pos, 0.0
    if not body.is_point:         # (M22): the barrier on the gap between the covering discs
        cx, cy = body.centre
        centre = q[:, :2] + np.column_stack([np.cos(q[:, 2]) * cx - np.sin(q[:, 2]) * cy,
                                             np.sin(q[:, 2]) * cx + np.cos(q[:, 2]) * cy])
        th = nbrs.theta
        nbr_centre = nbrs.pos + np.stack([np.cos(th) * cx - np.sin(th) * cy,
                                          np.sin(th) * cx + np.cos(th) * cy], axis=-1)
        cover = 2.0 * body.radius_cover
    gap = np.hypot(*np.moveaxis(centre[:, None, :] - nbr_centre, -1, 0)) - cover
    s = np.where(nbrs.mask, 0.5 * gap * gap, 1.0)
    pairs = np.where(nbrs.mask, potentials.collision(s, np.inf, *law.cfg.bump), 0.0)
    barrier = pairs.sum(axis=1) + obstacle_barrier(centre, law.obstacles, law.cfg.obstacle_bump,
                                                   cover / 2.0)
    return np.where(potential.line, to_line, to_target) + barrier


def obstacle_barrier(centre, obstacles, bump, rho):
    """(M15) on the clearance of a disc of radius ``rho`` about ``centre``; 0 without a map."""
    if obstacles is None:
        return np.zeros(len(centre))
    a, b, p = bump
    d = obstacles.clearance(centre) - rho
    far = d >= b
    return np.where(far, 0.0, potentials.collision(0.5 * np.where(far, b, d) ** 2, 0.5 * b * b,
                                                   a, b, p))


RACECAR = {'wheelbase': 0.325, 'max_steering': 0.8, 'init_radius': 2.5,
           'init_min_separation': 1.0, 'sensing_radius': 3.0,
           'footprint': '[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]'}


@pytest.mark.parametrize('over, modes', [
    ({'seed': 3}, {STAGE, DOCK}), ({'seed': 0, 'map': 'config/maps/pillars.yaml'}, {STAGE, DOCK}),
    ({'seed': 3, 'stage_path': 'reeds_shepp'}, {STAGE, DOCK}), ({'seed': 1, **RACECAR},
                                                                {STAGE, DOCK}),
    # the racecar does not reach DOCK among the pillars (tuned for the default car)
    ({'seed': 0, 'map': 'config/maps/pillars.yaml', **RACECAR, 'duration': 60}, {STAGE, YIELD})],
    ids=['paper', 'pillars', 'shortest car path', 'racecar body', 'racecar body, pillars'])
def test_the_speed_function_is_the_derivative_of_the_mode_potential(monkeypatch, over, modes):
    """
    S (M9) is dPhi_m/dt per unit speed in the driving frame, at every sample, in every mode.

    Central differences of Phi_m (mode_potential) along the car's own motion, dt either way
    at unit speed in the mode's drive direction, steering held: so V = -c tanh(g S) makes
    Phi_m fall at every sample whatever rho and mu do (the speed lemma). dt = 3e-6 s: a
    stretch's lam_t s^2 / 2 on an arc (the pillars map's planned paths) makes central
    differences at 1e-5 s err by 2.2e-6, at 3e-6 s by 1.3e-7 (the error of the differences,
    falling as dt^2). With a body the barrier is on the covers' gap (M22), which gets down
    to ~0.13 m, where the barrier's third derivative makes them err by ~1e-6 at 1e-5 s (1e-4
    s: 3e-3, 1e-6 s: 1e-6, the rounding floor): there dt = 1e-5 s, the tolerance 1e-5.
    """
    sim = Simulation(params.validate({'duration': 30, **over}))
    law, cfg = sim.loop.law, sim.loop.cfg
    tolerance, dt = (1e-6, 3e-6) if cfg.body.is_point else (1e-5, 1e-5)
    original = law._potential
    seen, worst = set(), [0.0]

    def moved(q, potential, direction, dt):
        u = np.column_stack([direction * potential.sign, np.zeros(len(q))])
        return bicycle_flow(q, u, dt, dt, cfg.wheelbase, cfg.max_steering)

    def check(q, goals, sample, stage):
        potential = original(q, goals, sample, stage)
        s0 = potential.speed_function(q, current=True)
        rate = (mode_potential(law, potential, moved(q, potential, 1.0, dt))
                - mode_potential(law, potential, moved(q, potential, -1.0, dt))) / (2.0 * dt)
        g = polar.polar(q, potential.polar_target, potential.polar_sigma)
        # away from the polar coordinates' singularities (e = 0, alpha = +-pi)
        regular = potential.line | ((g.e > 1e-2) & (np.abs(g.alpha) < 3.0)
                                    & (np.abs(g.vth) < 3.0))
        error = np.abs(rate - s0) / (1.0 + np.abs(s0))
        worst[0] = max(worst[0], float(np.max(error[regular], initial=0.0)))
        seen.update(law.mode[regular].tolist())
        return potential
    monkeypatch.setattr(law, '_potential', check)
    for k in range(sim.steps + 1):
        sim.step(k)
    assert worst[0] < tolerance
    assert modes <= seen and len(seen) >= 2 + (modes == {STAGE, DOCK}), seen


def test_after_a_late_tick_the_step_limiter_predicts_over_the_longer_hold(monkeypatch):
    """
    The step limiter's horizon: T while ticks come every T, the late hold (at most H) after one.

    With STAGE along planned paths, at 50 Hz (H = 3 T): a tick 4 T late makes the limiter
    predict over H, then over less and less as the even ticks come again, and over T once
    the late hold is a second old; a map that comes then keeps it (STAGE plans round it,
    along paths still). With the polar STAGE it stays T.
    """
    q, goal = np.array([[-6.0, 0.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 0.0]])
    polar_law = PoseController(params.validate({'stage_path': 'polar'}), 1)
    polar_law.reset(q, goal)
    for t in (0.0, 0.02, 0.12):                                       # a tick 5 T late
        polar_law(t, q, goal, Neighbours.empty(1))
    assert polar_law.limiter.horizon(polar_law.stages_on_paths) == polar_law.cfg.period
    cfg = params.validate({'stage_path': 'reeds_shepp'})
    law = PoseController(cfg, 1)
    periods = []
    original = step_limit.bicycle_flow

    def recording(q, u, period, *args):
        periods.append(period)
        return original(q, u, period, *args)
    monkeypatch.setattr(step_limit, 'bicycle_flow', recording)
    law.reset(q, goal)

    def tick(t):
        periods.clear()
        law(t, q, goal, Neighbours.empty(1))
        return law.limiter.horizon(law.stages_on_paths)
    assert all(tick(k * cfg.period) == cfg.period for k in range(200))    # to ulps: T
    assert set(periods) == {cfg.period}
    late = 203 * cfg.period
    assert tick(late) == cfg.hold_horizon and set(periods) == {cfg.hold_horizon}
    after = [tick(late + k * cfg.period) for k in range(1, 151)]          # 3 s of even ticks
    assert all(cfg.period < h <= cfg.hold_horizon for h in after[:25])    # the first 0.5 s
    assert after[24] < cfg.hold_horizon                  # 4 T exp(-0.5 s / 1 s) < H = 3 T
    assert np.all(np.diff(after) <= 0.0) and after[-1] == cfg.period
    tick(late + 151 * cfg.period + 0.08)                  # late again, then a map arrives
    law.use_map(occupancy_map.OccupancyMap.load('config/maps/pillars.yaml'))
    # STAGE plans round the map (M23), along paths still: the late hold (at most H) is kept
    assert law.limiter.horizon(law.stages_on_paths) == cfg.hold_horizon


def test_racecars_that_brake_dock_without_spending_their_switches():
    """
    config/racecar.yaml (braking at 4 m/s^2), seed 6: every car docks by 30 s (M9b).

    With the rest test on the target V (0 while the car still rolls) and the steering for
    the target's direction, robot 1 backed up and re-docked at its goal until its 30 mode
    switches were spent.
    """
    cfg = params.load('config/racecar.yaml', {'seed': 6, 'duration': 30.0})
    sim = Simulation(cfg)
    for k in range(sim.steps):
        sim.step(k)
    summary = sim.summary()
    assert summary['converged'], summary
    assert sim.loop.law.modes.switches.max() < sim.loop.law.gains.max_switches


def test_at_5_hz_every_car_docks_without_backing_up_again_and_again():
    """
    5 Hz, the paper's seed 0: every car docks by 30 s (M9c).

    With |V| up to c on the docking line a sample moved a car 0.4 m, its heading swung about
    the line, and it reached the goal 1.4 deg off: it backed up 1.5 m and docked again, the
    same way, until its 30 mode switches were spent (0 of 4 seeds converged).
    """
    sim = Simulation(params.validate({'rate_hz': 5.0, 'seed': 0, 'duration': 30.0}))
    for k in range(sim.steps + 1):
        sim.step(k)
    summary = sim.summary()
    assert summary['converged'] and summary['collisions'] == 0, summary
    assert summary['backups'] <= 1


def test_a_reversal_from_rest_is_no_chatter():
    """
    The damper halves rho when the law reverses a braking car that moves, not one at rest.

    Racecar seed 5 (braking): robots 2 and 6 met nose to nose at 4 s; with every sign change
    of a speed of 1e-4 m/s counted, rho fell to ~1e-3, robot 6 yielded at V ~ 1e-3 m/s and
    neither moved again in 60 s.
    """
    cfg = params.validate({'num_robots': 2, 'max_acceleration': 4.0, 'max_deceleration': 4.0})
    starts = np.array([[0.0, 0.0, 0.0], [50.0, 0.0, 0.0]])
    goals = np.array([[-6.0, 0.0, 0.0], [56.0, 0.0, 0.0]])
    loop = ControlLoop(cfg, starts, goals=goals)
    law, alone = loop.law, Neighbours.empty(2)
    v = loop.control(0.0, alone)[0, 0]
    for last_v, rho in ((-1e-4 * np.sign(v), 1.0), (-0.5 * np.sign(v), 0.5)):
        law.damper.last_v[:], law.damper.rho[:] = last_v, 1.0
        law(cfg.period, loop.model.configuration(loop.state), loop.goals, alone)
        assert law.damper.rho[0] == rho, last_v


def test_a_robot_that_leaves_yield_is_not_stuck_at_once():
    """
    Paper seed 15: a robot that leaves YIELD starts its speed clock again.

    With the speed clock kept through YIELD, robot 5 (slow while it yielded) left YIELD at
    6.12 s and, at the same sample, counted as stuck and yielded again. In racecar seed 47
    two robots did so every 2 s (8 s) to the end of the run, 11 m from their goals.
    """
    sim = Simulation(params.validate({'seed': 15, 'duration': 8.0}))
    events = []
    for k in range(sim.steps):
        sim.step(k)
        events += sim.loop.law.events
        sim.loop.law.events.clear()
    left = {(t, i) for t, i, old, _ in events if old == MODES[YIELD]}
    again = {(t, i) for t, i, _, new in events if new == MODES[YIELD]}
    assert left and not left & again, events


def test_a_braking_car_that_rocks_past_a_barriers_edge_counts_as_stuck():
    """
    Racecar seed 28: robots 1 and 2 met at 3 s and rocked to and fro (+-0.8 m/s, 0.16 m).

    The creep distance scaled with the racecar's turning radius (0.05 m) was shorter than
    the overshoot of a car braking at 4 m/s^2, so the creep clock never ran out: neither
    switched mode in 60 s. With creep_distance at least the braking distance from gain_c,
    one yields and the team converges by 31 s.
    """
    sim = Simulation(params.load('config/racecar.yaml', {'seed': 28, 'duration': 31.0}))
    for k in range(sim.steps):
        sim.step(k)
    summary = sim.summary()
    assert summary['converged'] and summary['yields'] >= 1, summary


def test_two_long_bodies_that_block_each_other_yield_and_pass():
    """
    config/box_body.yaml (a 0.6 x 0.3 m body), seed 18: robots 1 and 5 met head on at 20 s.

    Their axles stood 2.0 m apart, their covers' gap 1.3 m, inside the barrier's reach:
    with YIELD's "near" on the axles (1.5 m) neither counted as stuck; with it on the
    covers' gap they yielded, but rho had fallen to 1e-12 and the yield arc did not move
    them. With rho at 1 on entering YIELD they pass and the team converges by 25 s.
    """
    sim = Simulation(params.load('config/box_body.yaml', {'seed': 18, 'duration': 25.0}))
    for k in range(sim.steps):
        sim.step(k)
    summary = sim.summary()
    assert summary['converged'] and summary['collisions'] == 0, summary


@pytest.mark.parametrize('footprint, near', [('', False), (BOX, True)], ids=['point', 'box'])
def test_yields_near_is_the_gap_the_barrier_sees(footprint, near):
    """Two cars nose to nose, axles 1.9 m apart: 1.9 m - 2 rho_c between the box's covers."""
    cfg = params.validate({'num_robots': 2, 'footprint': footprint})
    starts = np.array([[0.0, 0.0, 0.0], [1.9, 0.0, np.pi]])
    loop = ControlLoop(cfg, starts, goals=np.array([[10.0, 0.0, 0.0], [-10.0, 0.0, np.pi]]))
    nbrs = sense(loop.poses, cfg.sensing_radius, loop.goals)
    law = loop.law
    sample = SampleGeometry(loop.model.configuration(loop.state), loop.goals, nbrs, law.docking,
                            law.ids, law.gains, cfg.body)
    assert (cfg.body.cover_gaps(starts, nbrs.poses)[0, 0] < law.gains.near) == near
    assert sample.near.tolist() == [near, near]
