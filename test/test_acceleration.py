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

"""A car's speed under acceleration limits (M1c): closed forms against brute force."""
from formation_control.control.world import World
from formation_control.core import acceleration, dynamics, models, params
import numpy as np
import pytest

A, B = 3.0, 5.0          # m/s^2: up, down


def brute_force(v, target, t, steps):
    """Integrate dv/dt towards ``target``: |v| shrinks at B (down to 0), grows at A (Euler)."""
    dt = t / steps
    s = path = 0.0
    for _ in range(steps):
        shrinking = v * target < 0.0 or abs(target) < abs(v)
        goal = 0.0 if v * target < 0.0 else target
        rate = B if shrinking else A
        new = v + np.clip(goal - v, -rate * dt, rate * dt)
        s += 0.5 * (v + new) * dt
        path += abs(0.5 * (v + new)) * dt
        v = new
    return v, s, path


@pytest.mark.parametrize('v, target, t', [(0.0, 2.0, 0.3), (0.0, 2.0, 1.0), (1.5, 0.2, 0.1),
                                          (1.5, 0.0, 0.5), (1.0, -1.0, 0.15), (1.0, -1.0, 0.6),
                                          (-2.0, 1.0, 0.45), (-0.3, -1.8, 0.2), (0.7, 0.7, 1.0)])
def test_the_ramp_is_the_integrated_speed(v, target, t):
    want = brute_force(v, target, t, 20_000)
    got = acceleration.ramp(np.array([v]), np.array([target]), t, A, B)
    np.testing.assert_allclose([g[0] for g in got], want, atol=2e-3)


def test_the_braking_distance_is_where_a_braking_car_stops():
    car = models.Car(1.0, 0.55, A, B)
    q = car.initial([[0.0, 0.0, 0.0]])
    q[0, 4] = 2.0
    q = car.advance(q, np.array([[0.0, 0.0]]), 1.0, 0.005)
    assert q[0, 4] == 0.0
    assert q[0, 0] == pytest.approx(acceleration.braking_distance(2.0, B), rel=1e-12)


def test_the_car_without_limits_is_the_bicycle_flow_with_its_speed():
    car = models.Car(1.0, 0.55)
    q = car.initial([[0.0, 1.0, 0.3], [2.0, 0.0, -1.0]])
    u = np.array([[1.5, 0.4], [-0.8, -2.0]])
    out = car.advance(q, u, 0.02, 0.005)
    np.testing.assert_array_equal(out[:, :4], dynamics.bicycle_flow(q[:, :4], u, 0.02, 0.005,
                                                                    1.0, 0.55))
    np.testing.assert_array_equal(out[:, 4], u[:, 0])


def test_the_car_with_limits_drives_a_ramp_along_the_bicycle():
    """With limits the car drives the ramp's displacement; its turn follows the path driven."""
    car = models.Car(1.0, 0.55, A, B)
    q = car.initial([[0.0, 0.0, 0.0]])
    out = car.advance(q, np.array([[2.0, 0.0]]), 0.5, 0.005)
    v, s, _ = acceleration.ramp(np.zeros(1), np.array([2.0]), 0.5, A, B)
    np.testing.assert_allclose(out[0, [0, 4]], [s[0], v[0]], rtol=1e-12)
    q[0, 3] = 0.3                                  # on a circle: heading = path / radius
    out = car.advance(q, np.array([[2.0, 0.0]]), 0.5, 0.005)
    assert out[0, 2] == pytest.approx(s[0] * np.tan(0.3), rel=1e-9)


def test_the_world_enforces_the_limits():
    cfg = params.validate({'num_robots': 2, 'max_acceleration': A, 'max_deceleration': B})
    world = World(cfg, np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]))
    speeds = []
    for k in range(60):
        world.command(0, 2.0 if k < 40 else -1.0, 0.0)
        world.command(1, 0.5, 0.0)
        world.step(0.02)
        speeds.append(world.odometry()[1][:, 0].copy())
    speeds = np.array(speeds)
    dv = np.diff(np.vstack([np.zeros(2), speeds]), axis=0)
    growing = np.abs(speeds) > np.abs(np.vstack([np.zeros(2), speeds])[:-1])
    assert np.all(np.abs(dv[growing]) <= A * 0.02 + 1e-12)
    assert np.all(np.abs(dv[~growing]) <= max(A, B) * 0.02 + 1e-12)
    assert speeds[-1, 0] < 0.0 and speeds[39, 0] == pytest.approx(2.0)
    assert speeds[10, 1] == pytest.approx(0.5)
