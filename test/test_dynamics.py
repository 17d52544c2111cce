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
Robot models and their flow under a held input, and the chained-form transformation.

The bicycle's closed form + quadrature, RK4 (math S1, S4.2).
"""
import math

from formation_control.core import dynamics
from formation_control.core.chained_form import car_inputs, goal_frame, to_chained
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

D = 1.0


def test_straight_line_and_circle_closed_forms():
    q0 = np.array([[1.0, -2.0, 0.3, 0.0], [0.0, 0.0, 0.0, 0.4]])
    u = np.array([[1.5, 0.0], [1.0, 0.0]])
    q = dynamics.hold(dynamics.bicycle, q0, u, 2.0, 0.005, D)
    np.testing.assert_allclose(q[0, :2], [1 + 3 * np.cos(0.3), -2 + 3 * np.sin(0.3)], atol=1e-12)
    r = D / np.tan(0.4)                                  # turning radius
    ang = 2.0 / r
    np.testing.assert_allclose(q[1, :3], [r * np.sin(ang), r * (1 - np.cos(ang)), ang], atol=1e-9)


STOP = 1.5       # rad, a steering stop out of reach of the inputs below


def test_the_bicycle_flow_matches_fine_rk4():
    """Random states and held inputs, omega = 0 and tiny omega included; 20 ms to 0.2 s."""
    rng = np.random.default_rng(1)
    q = np.column_stack([rng.normal(size=(60, 3)), rng.uniform(-0.55, 0.55, 60)])
    u = rng.uniform(-2, 2, (60, 2))
    u[:5, 1], u[5:10, 1] = 0.0, 1e-11
    for period in (0.02, 0.1, 0.2):
        fine = dynamics.hold(dynamics.bicycle, q, u, period, 1e-4, D)
        flow = dynamics.bicycle_flow(q, u, period, 0.005, D, STOP)
        np.testing.assert_allclose(flow, fine, atol=1e-12)


def test_the_steering_stops_at_its_limit_and_the_car_then_circles():
    """
    The steering stops at its limit, and the car then drives a circle.

    phi0 = 0.5, omega = 1 against a stop at 0.55: phi reaches it after 0.05 s, then the car
    drives the circle of radius d / tan(0.55).
    """
    q0, u = np.array([[0.0, 0.0, 0.0, 0.5]]), np.array([[1.0, 1.0]])
    at_stop = dynamics.bicycle_flow(q0, u, 0.05, 0.005, D, 0.55)
    assert at_stop[0, 3] == pytest.approx(0.55)
    later = dynamics.bicycle_flow(q0, u, 1.05, 0.005, D, 0.55)
    circle = dynamics.bicycle_flow(at_stop, np.array([[1.0, 0.0]]), 1.0, 0.005, D, 0.55)
    np.testing.assert_allclose(later, circle, atol=1e-12)
    assert np.isfinite(dynamics.bicycle_flow(q0, np.array([[2.0, 2.0]]), 10.0, 0.005, D,
                                             0.55)).all()


def test_rk4_is_fourth_order():
    q0 = np.array([[0.0, 0.0, 0.2, 0.1]])
    u = np.array([[1.0, 0.3]])
    exact = dynamics.hold(dynamics.bicycle, q0, u, 1.0, 1e-4, D)
    err = [np.abs(dynamics.hold(dynamics.bicycle, q0, u, 1.0, h, D) - exact).max()
           for h in (0.1, 0.05)]
    assert 12 < err[0] / err[1] < 20                     # halving h divides the error by ~16


def test_hold_splits_into_equal_substeps_no_longer_than_max():
    calls = []

    def f(x, u, p):
        calls.append(1)
        return u
    x = dynamics.hold(f, np.zeros((1, 2)), np.ones((1, 2)), 0.02, 0.005, None)
    assert len(calls) == 4 * 4                           # 4 sub-steps, 4 stages each
    np.testing.assert_allclose(x, [[0.02, 0.02]])


def test_chained_dynamics_eq9():
    z = np.array([[1.0, 2.0, 3.0, 4.0, 5.0]])
    u = np.array([[0.5, -1.0]])
    np.testing.assert_allclose(dynamics.chained(z, u), [[0.5, -1.0, 1.0, 1.5, 2.0]])


@settings(max_examples=100)
@given(st.integers(0, 100_000))
def test_chained_transform_derivatives(seed):
    """The car's z' under the input map is (u1, u2, z2 u1, z3 u1)."""
    rng = np.random.default_rng(seed)
    goal = np.array([[*rng.uniform(-10, 10, 2), rng.uniform(-np.pi, np.pi)]])
    q = np.array([[*rng.uniform(-10, 10, 2), goal[0, 2] + rng.uniform(-1.2, 1.2),
                   rng.uniform(-0.5, 0.5)]])
    u = rng.uniform(-2, 2, (1, 2))
    qdot = dynamics.bicycle(q, car_inputs(q, goal, u, D), D)
    eps = 1e-6
    zdot = (to_chained(q + eps * qdot, goal, D) - to_chained(q - eps * qdot, goal, D)) / (2 * eps)
    z = to_chained(q, goal, D)
    expected = [u[0, 0], u[0, 1], z[0, 1] * u[0, 0], z[0, 2] * u[0, 0]]
    np.testing.assert_allclose(zdot[0], expected, rtol=1e-5, atol=1e-5)


def test_goal_frame_at_the_paper_goals():
    """In world coordinates tan(th_f) is undefined at th_f = pi/2; in the goal frame it is 0."""
    goal = np.array([[10.0, 0.0, np.pi / 2]])
    xt, yt, tht = goal_frame(np.array([[10.0, -3.0, np.pi / 2, 0.0]]), goal)
    assert (xt[0], yt[0], tht[0]) == pytest.approx((-3.0, 0.0, 0.0))
    np.testing.assert_allclose(to_chained(np.array([[10.0, 0.0, np.pi / 2, 0.0]]), goal, D), 0,
                               atol=1e-12)


def test_the_car_model_steers_against_the_teams_max_steering():
    """The simulated car (models.make) stops its steering at max_steering, both ways."""
    from formation_control.core import models, params
    cfg = params.validate({'max_steering': 0.4})
    car = models.make(cfg)
    q = car.initial([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    u = np.array([[1.0, 2.0], [1.0, -2.0]])             # omega would take phi to +-4 rad
    for _ in range(100):
        q = car.advance(q, u, 0.02, cfg.integration_step)
    np.testing.assert_allclose(car.steering(q), [0.4, -0.4])
    # then it turns at the rate of the least turning radius: V tan(0.4) / d
    later = car.advance(q, u, 0.5, cfg.integration_step)
    turned = np.angle(np.exp(1j * (car.pose(later)[:, 2] - car.pose(q)[:, 2])))
    np.testing.assert_allclose(turned, [0.5 * math.tan(0.4) / cfg.wheelbase,
                                        -0.5 * math.tan(0.4) / cfg.wheelbase])
