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

"""The safety filter (math S4.4): against brute force over the hold, at low rates, late ticks."""
from formation_control.control.loop import ControlLoop
from formation_control.controllers.safety_filter import SafetyFilter, speed_bound
from formation_control.core import acceleration, models, params
from formation_control.core.dynamics import bicycle_flow
from formation_control.core.neighbours import Neighbours, sense
from formation_control.sim.simulator import Simulation
import numpy as np
import pytest

SLOW = params.validate({'rate_hz': 5.0})       # H = 0.3 s: a car covers 0.6 m in one hold


def closest_over_hold(cfg, q, u, samples=120):
    """Brute force: the smallest pairwise distance at ``samples`` instants of one hold H."""
    closest = np.inf
    for t in np.linspace(0.0, cfg.hold_horizon, samples + 1)[1:]:
        p = bicycle_flow(q, u, t, cfg.integration_step, cfg.wheelbase, cfg.max_steering)[:, :2]
        gap = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
        closest = min(closest, gap[np.triu_indices(len(q), 1)].min())
    return closest


def filtered(cfg, q, u):
    return SafetyFilter(cfg)(q, u, sense(q, cfg.sensing_radius))


def test_a_head_on_pair_at_5_hz_stops_short_of_the_margin():
    q = np.array([[0.0, 0.0, 0.0, 0.0], [0.7, 0.0, np.pi, 0.0]])
    full = np.array([[2.0, 0.0], [2.0, 0.0]])
    assert closest_over_hold(SLOW, q, full) < 0.1                  # unfiltered: they meet
    u = filtered(SLOW, q, full)
    # (M13): each closes at most half of the gap beyond the margin in one hold
    np.testing.assert_allclose(u[:, 0], (0.7 - SLOW.safety_margin) / (2 * SLOW.hold_horizon))
    assert closest_over_hold(SLOW, q, u) >= SLOW.safety_margin - 1e-9


def test_moving_away_or_steering_is_never_cut():
    q = np.array([[0.0, 0.0, np.pi, 0.3], [0.2, 0.0, np.pi, 0.0]])
    u = np.array([[2.0, 1.5], [-2.0, -1.0]])       # robot 0 drives away, robot 1 reverses away
    np.testing.assert_array_equal(filtered(SLOW, q, u), u)


@pytest.mark.parametrize('size', [2, 3, 6])
def test_random_dense_groups_keep_the_margin_over_every_hold(size):
    rng = np.random.default_rng(size)
    met_unfiltered = 0
    for _ in range(150):
        q = np.column_stack([rng.uniform(-0.4, 0.4, (size, 2)), rng.uniform(-np.pi, np.pi, size),
                             rng.uniform(-SLOW.max_steering, SLOW.max_steering, size)])
        gap = np.hypot(*(q[:, None, :2] - q[None, :, :2]).transpose(2, 0, 1))
        if gap[np.triu_indices(size, 1)].min() < SLOW.safety_margin:
            continue
        u = rng.uniform(-2.0, 2.0, (size, 2))
        met_unfiltered += closest_over_hold(SLOW, q, u, 30) < SLOW.safety_margin
        assert closest_over_hold(SLOW, q, filtered(SLOW, q, u), 30) >= SLOW.safety_margin - 1e-9
    assert met_unfiltered >= 10                     # the cases are ones the filter must act in


def test_a_stale_pose_widens_by_what_the_neighbour_can_have_driven():
    q = np.array([[0.0, 0.0, 0.0, 0.0]])
    nbrs = Neighbours.empty(1, 1)
    nbrs.pos[0, 0], nbrs.mask[0, 0] = (1.0, 0.0), True
    cfg = params.validate({'rate_hz': 10.0})
    args = (q, np.array([2.0]), nbrs, cfg.safety_margin, cfg.hold_horizon, 0.0, cfg.gain_c)
    fresh = speed_bound(*args)
    nbrs.age[0, 0] = 0.1
    np.testing.assert_allclose(speed_bound(*args), fresh - cfg.gain_c * 0.1 / (2 * 0.15))
    nbrs.age[0, 0] = 0.5               # silent: it may be 1 m closer, on top of us
    np.testing.assert_allclose(speed_bound(*args), 0.0)


@pytest.mark.parametrize('over, horizon', [
    ({}, 0.06),                                     # 50 Hz: hold_min_time, 3 periods
    ({'rate_hz': 10.0}, 0.15),                      # 10 Hz: hold_limit, 1.5 periods
    ({'hold_min_time': 0.0}, 0.03),
    ({'rate_hz': 20.0, 'hold_limit': 4.0}, 0.2),
])
def test_a_late_tick_holds_the_input_for_h_then_stands_still(over, horizon):
    """H = max(hold_limit T, hold_min_time): the car drives all of H, then stands."""
    cfg = params.validate({'num_robots': 2, **over})
    assert cfg.hold_horizon == pytest.approx(horizon, rel=1e-12)
    u = np.array([[2.0, 2.0], [-1.0, -2.0]])
    late, on_time, short = (ControlLoop(cfg, [[0.0, 0.0, 0.0], [5.0, 5.0, 0.0]]) for _ in '123')
    late.advance(u, 10 * cfg.period)
    on_time.advance(u, cfg.hold_horizon)
    short.advance(u, 0.99 * cfg.hold_horizon)
    np.testing.assert_array_equal(late.state, on_time.state)
    assert np.abs(late.state - short.state).max() > 1e-4       # it drove for all of H
    assert np.all(np.abs(late.steering) <= cfg.max_steering)


def test_the_pose_law_in_a_dense_crowd_at_5_hz_keeps_the_margin():
    over = {'num_robots': 24, 'init_radius': 0.8, 'formation_radius': 20.0, 'rate_hz': 5.0,
            'duration': 12.0, 'seed': 3}
    guarded = Simulation(params.validate(over))
    bare = Simulation(params.validate({**over, 'safety_filter': 'off'}))
    for sim in (guarded, bare):
        for k in range(sim.steps):
            sim.step(k)
    assert guarded.loop.safety_cuts() > 0
    assert guarded.metrics.min_separation[0] >= guarded.cfg.safety_margin
    assert bare.metrics.min_separation[0] < 0.1        # the same crowd collides without it


@pytest.mark.parametrize('over, needle', [
    ({'rate_hz': 1.0}, "'rate_hz' = 1 is invalid with the safety filter: allowed >= 3.19149 "),
    ({'safety_margin': 3.0}, "'safety_margin' = 3 is invalid with the safety filter"),
    ({'hold_min_time': 0.5}, "'hold_min_time' = 0.5 is invalid with the safety filter: "
     'allowed <= 0.47 s'),
    ({'max_deceleration': 1.0}, "'max_deceleration' = 1 is invalid with the safety filter and "
     'sensing_radius = 2: allowed >= 2.43902 m/s'),
    ({'max_deceleration': 1.0}, 'or sensing_radius >= 4.36 m'),
    ({'footprint': '[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]',
      'safety_margin': 1.2}, "'safety_margin' = 1.2 is invalid with the safety filter: allowed "
     '< sensing_radius = 2 - 0.9092 m of the body'),
    ({'model': 'chained', 'controller': 'chained', 'safety_filter': 'on'},
     "'safety_filter' = 'on' is invalid for model 'chained'"),
])
def test_settings_the_filter_cannot_keep_are_refused(over, needle):
    with pytest.raises(params.ConfigError, match=needle.replace('(', r'\(')):
        params.validate(over)


def test_auto_is_on_for_the_pose_law_only():
    assert params.validate({}).safety_on
    assert not params.validate({'controller': 'paper'}).safety_on
    assert params.validate({'controller': 'paper', 'safety_filter': 'on'}).safety_on
    assert params.validate({'rate_hz': 1.0, 'safety_filter': 'off'}).period == 1.0
    assert params.validate({'rate_hz': 3.1915}).safety_on     # the smallest rate named above


def test_a_car_driving_into_a_wall_at_5_hz_stops_a_margin_short(tmp_path):
    from formation_control.core.occupancy_map import OccupancyMap
    wall = np.zeros((40, 80), dtype=bool)
    wall[:, 60:] = True                                # x >= 3.0 m is wall (5 cm cells)
    obstacles = OccupancyMap(wall, 0.05)
    cfg = params.validate({'num_robots': 2, 'rate_hz': 5.0})
    loop = ControlLoop(cfg, [[0.5, 1.0, 0.0], [0.5, 0.3, np.pi]], obstacles=obstacles)
    closest = np.inf
    for _ in range(40):
        u = np.array([[2.0, 0.0], [-2.0, 0.0]])        # both drive at x = 3 m, full speed
        u = loop.safety(loop.state, u, Neighbours.empty(2))
        loop.advance(u)
        closest = min(closest, obstacles.clearance(loop.poses[:, :2]).min())
    assert np.sum(loop.safety.cuts) > 0
    assert closest >= cfg.safety_margin
    assert loop.poses[:, 0].max() > 3.0 - 0.5          # it got close, then stopped


RACECAR_BRAKING = params.validate({
    'rate_hz': 10.0, 'wheelbase': 0.325, 'max_steering': 0.8, 'sensing_radius': 3.0,
    'footprint': '[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]',
    'max_acceleration': 4.0, 'max_deceleration': 4.0})


def stopping_invariant(cfg, q):
    """(M13b)'s invariant: covers' gap - m >= lambda (D(v_i) + D(v_j)) for every pair."""
    body, decel = cfg.body, cfg.acceleration_limits[1]
    lam = body.centre_motion(np.tan(cfg.max_steering) / cfg.wheelbase)[0]
    c = body.centres(q[:, :3])
    i, j = np.triu_indices(len(q), 1)
    gap = np.hypot(*(c[i] - c[j]).T) - 2.0 * body.radius_cover
    stop = lam * acceleration.braking_distance(q[:, 4], decel)
    return gap - cfg.safety_margin - stop[i] - stop[j]


def closest_bodies_through_the_stop(cfg, q, u, samples=40):
    """Brute force: the least body gap while ``u`` is held for H, then while braking to rest."""
    car = models.make(cfg)
    body = cfg.body
    i, j = np.triu_indices(len(q), 1)
    closest, state = np.inf, q
    stop_time = cfg.gain_c / cfg.acceleration_limits[1]
    for inputs, span in ((u, cfg.hold_horizon), (np.zeros_like(u), stop_time)):
        step = span / samples
        for _ in range(samples):
            state = car.advance(state, inputs, step, cfg.integration_step)
            closest = min(closest, body.gaps(state[i, :3], state[j, :3]).min())
        if inputs is u:
            after_hold = state
    return closest, after_hold


def random_moving_group(cfg, rng, size):
    """Random states (x, y, theta, phi, v), each car towards the next, that can all stop apart."""
    while True:
        xy = rng.uniform(-1.0, 1.0, (size, 2))
        to_next = np.roll(xy, -1, axis=0) - xy             # each aims near the next one
        heading = np.arctan2(to_next[:, 1], to_next[:, 0]) + rng.uniform(-0.5, 0.5, size)
        q = np.column_stack([xy, heading, rng.uniform(-cfg.max_steering, cfg.max_steering, size),
                             rng.uniform(0.0, 1.0, size) * rng.uniform(0.0, cfg.gain_c)])
        if stopping_invariant(cfg, q).min() >= 0.0:
            return q


@pytest.mark.parametrize('size', [3, 5])
def test_braking_bodies_keep_the_margin_and_can_still_stop_at_the_next_sample(size):
    """
    The claim of (M13b): filtered targets keep the bodies m apart through the hold and a stop.

    From states that can all stop apart, every body gap stays >= m over the hold and any
    braking after it, and at the next sample they can all stop apart again.
    """
    cfg = RACECAR_BRAKING
    rng = np.random.default_rng(size)
    unfiltered_touch = 0
    for _ in range(60):
        q = random_moving_group(cfg, rng, size)
        u = np.column_stack([rng.uniform(0.0, 2.0, size) * np.sign(q[:, 4]),
                             rng.uniform(-2.0, 2.0, size)])
        nbrs = sense(q, cfg.sensing_radius, speeds=q[:, 4])
        unfiltered_touch += closest_bodies_through_the_stop(cfg, q, u, 20)[0] < cfg.safety_margin
        kept = SafetyFilter(cfg)(q, u, nbrs)
        closest, after = closest_bodies_through_the_stop(cfg, q, kept)
        assert closest >= cfg.safety_margin - 1e-9
        assert stopping_invariant(cfg, after).min() >= -1e-9
    assert unfiltered_touch >= 5, unfiltered_touch   # cases the filter must act in


def test_a_braking_pair_head_on_stops_a_margin_apart_where_the_instant_filter_touches():
    """Two racecars at 2 m/s head on: with braking in the filter they stop apart."""
    cfg = RACECAR_BRAKING
    q = np.array([[0.0, 0.0, 0.0, 0.0, 0.0], [3.2, 0.0, np.pi, 0.0, 0.0]])
    runs = {}
    for name, over in (('braking', {}), ('instant', {'max_deceleration': 0.0})):
        filt = SafetyFilter(params.validate({**cfg.values, **over}))
        loop_cfg = cfg
        state, car, closest = q.copy(), models.make(loop_cfg), np.inf
        for _ in range(40):
            u = filt(state, np.array([[2.0, 0.0], [2.0, 0.0]]),
                     sense(state, cfg.sensing_radius, speeds=state[:, 4]))
            for _ in range(10):
                state = car.advance(state, u, cfg.period / 10, cfg.integration_step)
                closest = min(closest, cfg.body.gaps(state[:1, :3], state[1:, :3])[0])
        runs[name] = closest
    assert runs['braking'] >= cfg.safety_margin
    assert runs['instant'] < cfg.safety_margin        # it assumed the cars stop at once
