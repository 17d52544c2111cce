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

"""Potentials (math S2) against closed forms, quadrature and finite differences."""
from formation_control.core import potentials as pot
from formation_control.core.neighbours import sense
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import betainc

A, B = 1.0, 1.5
SA, SB = A * A / 2, B * B / 2
in_band = st.floats(SA + 1e-3, SB - 1e-3)


def h_closed_p2(s):
    t = np.clip((s - SA) / (SB - SA), 0, 1)
    return 1 - 10 * t ** 3 + 15 * t ** 4 - 6 * t ** 5


def central(f, x, eps=1e-6):
    return (f(x + eps) - f(x - eps)) / (2 * eps)


@given(st.floats(0.01, 3.0))
def test_bump_p2_matches_closed_form(s):
    assert pot.bump(s, A, B, 2) == pytest.approx(h_closed_p2(s), abs=1e-12)


@pytest.mark.parametrize('p', [2, 3, 5])
@pytest.mark.parametrize('s', [0.6, 0.8, 1.0])
def test_bump_matches_quadrature_of_eq6(p, s):
    f = lambda v: max(v - SA, 0) ** p * max(SB - v, 0) ** p  # noqa: E731
    expected = 1 - quad(f, SA, s)[0] / quad(f, SA, SB)[0]
    assert pot.bump(s, A, B, p) == pytest.approx(expected, abs=1e-10)


@pytest.mark.parametrize('p', [2, 4, 10, 20])
def test_bump_polynomial_equals_scipys_incomplete_beta(p):
    s = np.linspace(SA, SB, 1001)
    expected = 1.0 - betainc(p + 1, p + 1, (s - SA) / (SB - SA))
    np.testing.assert_allclose(pot.bump(s, A, B, p), expected, rtol=0, atol=1e-14)


@settings(max_examples=200)
@given(in_band, st.integers(2, 6))
def test_bump_derivative_is_finite_difference(s, p):
    fd = central(lambda x: pot.bump(x, A, B, p), s)
    assert pot.bump_derivative(s, A, B, p) == pytest.approx(fd, rel=1e-5, abs=1e-7)


def test_bump_derivative_p2_closed_form():
    s = np.linspace(SA, SB, 50)
    t = (s - SA) / (SB - SA)
    np.testing.assert_allclose(pot.bump_derivative(s, A, B, 2),
                               -30 * t ** 2 * (1 - t) ** 2 / (SB - SA), atol=1e-12)


@given(st.floats(0.0, SA), st.floats(SB, 100.0), st.integers(2, 8))
def test_bump_is_one_inside_a_and_zero_beyond_b(s_in, s_out, p):
    assert pot.bump(s_in, A, B, p) == 1.0
    assert pot.bump(s_out, A, B, p) == 0.0
    assert pot.bump_derivative(s_in, A, B, p) == 0.0 == pot.bump_derivative(s_out, A, B, p)


@pytest.mark.parametrize('p', [2, 3, 7])
def test_bump_arrays_equal_the_polynomial_at_every_point_bit_for_bit(p):
    """Arrays evaluate the polynomials in the band a..b only; elsewhere the exact values."""
    s = np.concatenate([np.linspace(0.0, 2 * SB, 997), [SA, SB, np.nextafter(SA, 1.0)]])
    assert s.size >= pot.BAND_MIN_SIZE        # the array path, not the whole-array one
    for f in (pot.bump, pot.bump_derivative):
        whole = np.array([f(x, A, B, p) for x in s])        # a scalar: the polynomial itself
        part = f(s, A, B, p)
        assert np.array_equal(part, whole) and np.array_equal(np.signbit(part),
                                                              np.signbit(whole))


@settings(max_examples=200)
@given(st.floats(0.02, SB + 0.5), st.floats(1.2, 100.0), st.integers(2, 5))
def test_collision_derivative_is_finite_difference(s, s_f, p):
    fd = central(lambda x: pot.collision(x, s_f, A, B, p), s, eps=1e-7 * max(s, 1e-3))
    assert pot.collision_derivative(s, s_f, A, B, p) == pytest.approx(fd, rel=2e-5, abs=1e-6)


def test_collision_closed_form_and_limits():
    s_f = 50.0
    s = np.array([0.3, 0.7, 1.0])
    np.testing.assert_allclose(pot.collision(s, s_f, A, B),
                               (1 / s - 1 / s_f) ** 2 * h_closed_p2(s))
    assert pot.collision(1e-8, s_f, A, B) > 1e14            # -> infinity as distance -> 0
    assert pot.collision(s_f, s_f, A, B) == 0.0              # zero at the desired distance
    assert pot.collision(SB + 0.1, np.inf, A, B) == 0.0      # and beyond b
    assert np.all(np.diff(pot.collision(np.linspace(0.01, SB, 200), np.inf, A, B)) <= 0)


def test_collision_force_figures_of_spec():
    """
    The collision force of two neighbouring goals of the paper's octagon (R_f = 10).

    |beta'| ||q|| is 15.7 at 1 m, 8.7 at 1.25 m, 0 from 1.5 m.
    """
    s_f = (2 * 10 * np.sin(np.pi / 8)) ** 2 / 2
    for dist, expected in ((1.0, 15.7), (1.25, 8.7), (1.5, 0.0), (1.8, 0.0)):
        bp = pot.collision_derivative(dist ** 2 / 2, s_f, A, B)
        assert abs(bp) * dist == pytest.approx(expected, abs=0.05)


def test_wrap_angle_range():
    a = np.linspace(-20, 20, 4001)
    w = pot.wrap_angle(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    assert pot.wrap_angle(-np.pi) == pytest.approx(np.pi)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_gradient_is_numerical_gradient_of_total_potential(seed):
    """Omega_i = dPhi/dq_i (eq. 21 corrected) with every pair sensed."""
    rng = np.random.default_rng(seed)
    n = 4
    q_f = np.column_stack([rng.uniform(-8, 8, (n, 2)), rng.uniform(-2.5, 2.5, n), np.zeros(n)])
    # headings off the goal's by less than pi - 0.01: the wrapped error is smooth there
    q = np.column_stack([rng.uniform(-1, 1, (n, 2)), q_f[:, 2] + rng.uniform(-3.13, 3.13, n),
                         rng.uniform(-0.5, 0.5, n)])
    d = q_f[:, None, :2] - q_f[None, :, :2]
    s_goal = 0.5 * np.sum(d * d, axis=-1)
    np.fill_diagonal(s_goal, np.inf)
    nbrs = sense(q[:, :3], 1e6, q_f)
    adjacency = np.ones((n, n), dtype=bool)
    omega = pot.gradient(q, q_f, nbrs, (A, B, 2))
    eps = 1e-6
    # central differences lose ~1e-16 |Phi| / eps to rounding: Phi is large for close pairs
    rounding = 1e-9 * abs(pot.total_potential(q, q_f, s_goal, (A, B, 2), adjacency))
    for i in range(n):
        for k in range(4):
            dq = np.zeros_like(q)
            dq[i, k] = eps
            fd = (pot.total_potential(q + dq, q_f, s_goal, (A, B, 2), adjacency)
                  - pot.total_potential(q - dq, q_f, s_goal, (A, B, 2), adjacency)) / (2 * eps)
            assert omega[i, k] == pytest.approx(fd, rel=1e-4, abs=1e-4 + rounding)
