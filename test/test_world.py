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

"""The twist interface (M1a) and the world's cars: the same flow as the simulator's."""
from formation_control.control.loop import ControlLoop
from formation_control.control.world import World
from formation_control.core import params, twist
from formation_control.core.neighbours import sense
import numpy as np

CFG = params.validate({'num_robots': 4})


def test_twist_round_trip_and_standstill():
    phi = np.array([0.3, -0.5, 0.0, 0.2])
    v = np.array([1.5, -0.7, 2.0, 0.0])
    w_z = twist.yaw_rate(v, phi, 1.0)
    np.testing.assert_allclose(w_z, v * np.tan(phi))
    back = twist.steering(v, w_z, 1.0, np.full(4, 0.1), twist.STANDSTILL)
    np.testing.assert_allclose(back, [0.3, -0.5, 0.0, 0.1])     # the last one: held


def test_yaw_from_a_quaternion():
    th = np.linspace(-3.1, 3.1, 13)
    np.testing.assert_allclose(twist.yaw_from_quaternion(*twist.quaternion_from_yaw(th)), th)
    # a quaternion with roll and pitch: yaw is the rotation about z of the heading
    half = 0.5 * np.array([0.3, 0.2, 1.0])
    cr, sr, cp, sp, cy, sy = (f(h) for h in half for f in (np.cos, np.sin))
    q = (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
         cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)
    np.testing.assert_allclose(twist.yaw_from_quaternion(*q), 1.0)


def drive_both(cfg, steps):
    """Close the control loop over its own car and over the world's twist interface."""
    internal = ControlLoop(cfg, np.array([[0.0, 0.0, 0.3], [0.5, 0.2, -2.0],
                                          [-0.4, 0.1, 1.0], [0.1, -0.6, 2.5]]),
                           np.array([[5.0, 0.0, 0.0], [0.0, 5.0, 1.0],
                                     [-5.0, 0.0, 2.0], [0.0, -5.0, -1.0]]))
    external = ControlLoop(cfg, internal.poses, internal.goals)
    world = World(cfg, internal.poses)
    for k in range(steps):
        t = k * cfg.period
        u = internal.control(t, sense(internal.poses, cfg.sensing_radius, internal.goals))
        internal.advance(u)
        u = external.control(t, sense(external.poses, cfg.sensing_radius, external.goals))
        w_z, phi = twist.command(u, external.steering, cfg.period, cfg.wheelbase,
                                 cfg.max_steering)
        for i, (v, w) in enumerate(zip(u[:, 0], w_z)):
            world.command(i, v, w)
        world.step(cfg.period)
        pose, _ = world.odometry()
        external.state = np.column_stack([pose[:, :2], external.state[:, 2] + np.angle(
            np.exp(1j * (pose[:, 2] - external.state[:, 2]))), phi, external.state[:, 4]])
    return internal, external, world


def test_the_world_behind_twists_drives_the_cars_as_the_simulator_does():
    # 200 samples: the first at which a car would steer at standstill is the 203rd, a cusp of
    # robot 2 (|V| = 2e-5 m/s), where the twist cannot follow the simulator (next test)
    internal, external, world = drive_both(CFG, 200)
    start = np.array([[0.0, 0.0], [0.5, 0.2], [-0.4, 0.1], [0.1, -0.6]])
    moved = np.hypot(*(internal.poses[:, :2] - start).T)
    assert moved.min() > 0.2 and moved.max() > 3.0
    np.testing.assert_allclose(world.state, internal.state, atol=1e-6)
    np.testing.assert_allclose(external.state[:, :4], internal.state[:, :4], atol=1e-6)


def test_at_standstill_the_wheels_stay():
    world = World(CFG, np.zeros((4, 3)), timeout=1.0)
    world.command(0, 1.0, twist.yaw_rate(1.0, 0.4, 1.0))
    world.step(0.5)
    assert world.state[0, 3] == 0.4                        # reached at the rate bound c
    world.command(0, 0.0, 0.0)
    world.step(0.1)
    assert world.state[0, 3] == 0.4 and world.speed[0, 1] == 0.0


def test_latency_noise_and_timeout():
    world = World(CFG, np.zeros((4, 3)), latency=0.1, timeout=0.5, noise=(0.01, 0.0), seed=3)
    world.command(0, 1.0, 0.0)
    world.step(0.05)
    assert world.state[0, 0] == 0.0                        # not yet due
    world.step(0.05)
    world.step(0.05)
    assert world.state[0, 0] > 0.0
    for _ in range(20):
        world.step(0.05)
    stopped = world.state[0, 0]
    world.step(0.05)
    assert world.state[0, 0] == stopped                    # 0.5 s without a command: stopped
    pose, _ = world.odometry()
    assert 0.0 < np.std(pose[:, 1]) < 0.05                 # noisy around y = 0
    again = World(CFG, np.zeros((4, 3)), noise=(0.01, 0.0), seed=3)
    np.testing.assert_array_equal(again.odometry()[0], World(
        CFG, np.zeros((4, 3)), noise=(0.01, 0.0), seed=3).odometry()[0])


def test_a_command_is_driven_for_the_hold_horizon_from_its_stamp_and_no_longer():
    """
    By default the world drives a command for H (S4.4) from its stamp, as the filter assumes.

    A command that arrives later than its stamp drives for what is left of H; one older than
    H on arrival is not driven at all.
    """
    hold = CFG.hold_horizon
    assert abs(hold - 3 * CFG.period) < 1e-12
    world = World(CFG, np.zeros((4, 3)))
    world.command(0, 1.0, 0.0)
    world.command(1, 1.0, 0.0, stamp=-CFG.period)     # sent one period before it arrived
    world.command(2, 1.0, 0.0, stamp=-hold)           # as old as H when it arrives
    for _ in range(6):
        world.step(CFG.period)
    np.testing.assert_allclose(world.state[:3, 0], [hold, hold - CFG.period, 0.0], atol=1e-12)


def test_a_car_that_must_steer_at_rest_creeps_unless_parked():
    u = np.array([[0.0, 1.0], [0.0, -1.0], [0.0, 1.0], [1.0, 1.0], [0.0, 0.0]])
    out = twist.creep(u, np.array([1.0, -1.0, 1.0, 1.0, 1.0]),
                      np.array([False, False, True, False, False]))
    np.testing.assert_array_equal(out[:, 0], [twist.CREEP, -twist.CREEP, 0.0, 1.0, 0.0])
    np.testing.assert_array_equal(out[:, 1], u[:, 1])
    assert twist.CREEP >= 10 * twist.STANDSTILL        # the twist then carries the steering


def test_lockstep_needs_the_external_plant():
    import pytest
    with pytest.raises(params.ConfigError, match="'lockstep' = True is invalid with plant "
                                                 "'internal': allowed with plant 'external'"):
        params.validate({'lockstep': True})
    assert params.validate({'lockstep': True, 'plant': 'external'}).lockstep
    with pytest.raises(params.ConfigError, match="'lockstep' = 'yes' is invalid: allowed true "
                                                 'or false'):
        params.validate({'lockstep': 'yes', 'plant': 'external'})


def test_blending_odometry_filters_its_noise_and_keeps_theta_continuous():
    rng = np.random.default_rng(1)
    truth = np.array([[1.0, 2.0, 3.1]])
    q = np.array([[0.0, 0.0, -3.1, 0.2]])
    first = twist.blend(q, truth, [1.0])
    np.testing.assert_allclose(first, [[1.0, 2.0, -3.1 + (6.2 - 2 * np.pi)]])   # wrapped
    est = np.column_stack([first, [0.2]])
    raw, filtered = [], []
    for _ in range(2000):
        z = truth + rng.normal(0.0, 0.01, (1, 3))
        est[:, :3] = twist.blend(est, z, [0.02])
        raw.append(z[0, 0])
        filtered.append(est[0, 0])
    assert np.std(filtered[200:]) < 0.2 * np.std(raw[200:])     # sqrt(0.02 / 1.98) = 0.1
    assert abs(np.mean(filtered[200:]) - 1.0) < 0.003


def test_a_command_steers_to_the_end_of_the_period_and_not_at_standstill():
    u = np.array([[1.0, 2.0], [1.0, -2.0], [0.0, 2.0], [-0.5, 1.0]])
    phi = np.array([0.1, -0.5, 0.2, 0.0])
    w_z, phi_next = twist.command(u, phi, 0.02, 1.0, 0.55)
    np.testing.assert_allclose(phi_next, [0.14, -0.54, 0.2, 0.02])     # the third: at rest
    np.testing.assert_allclose(w_z, u[:, 0] * np.tan(phi_next))
    _, clipped = twist.command(np.array([[1.0, 2.0]]), np.array([0.54]), 0.02, 1.0, 0.55)
    assert clipped[0] == 0.55
