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
Goal and collision-avoidance potentials (math S2).

All functions are vectorised over numpy arrays and take the half squared
distance ``s = ||p_i - p_j||^2 / 2`` as their argument, as the paper does.
"""
import math

import numpy as np

BAND_MIN_SIZE = 256     # entries: from here on the polynomials are evaluated in the band only


def wrap_angle(a):
    """Wrap angles to (-pi, pi] (math S1)."""
    a = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def half_square(d):
    """Return s = ||d||^2 / 2 of vectors d (..., 2), the pair argument of the potentials."""
    return 0.5 * (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1])


def bump(s, a, b, p=2):
    """h(s) = 1 - I_t(p+1, p+1): 1 for distance <= a, 0 for >= b (eq. 6-7)."""
    return bump_and_derivative(s, a, b, p)[0]


def bump_derivative(s, a, b, p=2):
    """dh/ds = -t^p (1-t)^p / (B(p+1, p+1) (B - A)), 1/B(p+1, p+1) = (2p+1) C(2p, p) (eq. 6-7)."""
    return bump_and_derivative(s, a, b, p)[1]


def bump_and_derivative(s, a, b, p=2):
    """
    Return h(s) and dh/ds, t = (s - A) / (B - A) clipped to [0, 1], A = a^2/2, B = b^2/2.

    The polynomials are evaluated only inside the band, 0 < t < 1; at t = 0 and t = 1 they
    take exact values (h 1 or 0, dh/ds -0.0), so arrays get bit for bit the polynomials'
    values at a fraction of the cost: a padded (N, K) neighbour array's entries mostly lie
    outside the band. Below BAND_MIN_SIZE entries the whole array is evaluated (the same
    values, fewer numpy calls).
    """
    A, B = 0.5 * a * a, 0.5 * b * b
    width = B - A
    t = np.clip((np.asarray(s, dtype=float) - A) / width, 0.0, 1.0)
    scale = (2 * p + 1) * math.comb(2 * p, p)

    def polynomials(x):
        tp, up = _powers(x, 2 * p + 1), _powers(1.0 - x, p)
        return 1.0 - _regularized_beta(tp, up, p), -scale * tp[p] * up[p] / width
    if np.size(t) < BAND_MIN_SIZE:
        return polynomials(t)
    band = (t > 0.0) & (t < 1.0)
    h, dh = np.where(t >= 1.0, 0.0, 1.0), np.full(t.shape, -0.0)
    h[band], dh[band] = polynomials(t[band])
    return h, dh


def _regularized_beta(tp, up, p):
    """
    I_t(p+1, p+1) for an integer p: a polynomial, the binomial tail (M2).

    I_t(p+1, p+1) = sum_{j=p+1}^{2p+1} C(2p+1, j) t^j (1-t)^(2p+1-j), the chance of at least
    p+1 successes in 2p+1 trials of chance t; ``tp`` and ``up`` are the powers of t and 1 - t
    (:func:`_powers`, up to 2p+1 and p).
    """
    n = 2 * p + 1
    return sum(math.comb(n, j) * tp[j] * up[n - j] for j in range(p + 1, n + 1))


def _powers(x, k):
    """
    [x^0, x^1, ..., x^k] for an integer k >= 0, each the one before times x (x^0 = 1.0).

    Not ``x ** j``: on CPUs with AVX-512 numpy's pow for arrays is a SIMD one that differs in
    the last bit from the scalar pow at ~5 % of the points; IEEE products are the same for a
    scalar, any array and any CPU (test_potentials.py: arrays equal scalars bit for bit).
    """
    powers = [1.0]
    for _ in range(k):
        powers.append(powers[-1] * x)
    return powers


def collision(s, s_f, a, b, p=2):
    """beta(s) = (1/s - 1/s_f)^2 h(s) (math S2.1, replaces eq. 5)."""
    g = 1.0 / s - 1.0 / s_f
    return g * g * bump(s, a, b, p)


def collision_derivative(s, s_f, a, b, p=2):
    """beta'(s) = h' (1/s - 1/s_f)^2 - 2 h (1/s - 1/s_f) / s^2 (math S2.1)."""
    g = 1.0 / s - 1.0 / s_f
    h, dh = bump_and_derivative(s, a, b, p)
    return dh * g * g - 2.0 * h * g / (s * s)


def goal_potential(q, q_f):
    """Return gamma = 0.5 ||q - q_f||^2 with the heading difference wrapped (eq. 2)."""
    e = _goal_error(q, q_f)
    return 0.5 * np.sum(e * e, axis=-1)


def _goal_error(q, q_f):
    e = np.asarray(q, dtype=float) - np.asarray(q_f, dtype=float)
    e[..., 2] = wrap_angle(e[..., 2])
    return e


def collision_force(p_i, nbrs, bump_params, s_goal=None):
    """
    sum_j beta'_ij (p_i - p_j) over sensed neighbours: the collision part of eq. (21).

    ``p_i`` is (N, 2); ``nbrs`` a :class:`~formation_control.neighbours.Neighbours`;
    ``s_goal`` overrides the neighbours' s_f (np.inf: the barrier h/s^2). Returns (N, 2).
    """
    a, b, p = bump_params
    d = p_i[:, None, :] - nbrs.pos
    s = np.where(nbrs.mask, half_square(d), b * b)     # padding: beyond the barrier's reach b
    s_f = nbrs.s_goal if s_goal is None else s_goal
    bp = np.where(nbrs.mask, collision_derivative(s, s_f, a, b, p), 0.0)
    return np.einsum('nk,nkc->nc', bp, d)


def obstacle_barrier(p_i, obstacles, bump_params):
    """
    beta_o = (1/s_o - 1/B)^2 h(s_o) of each robot's clearance d, s_o = d^2/2 (M15).

    The collision potential (M3) on the distance to the map's obstacles with s_f = B = b^2/2:
    infinite at contact, zero with zero slope from b on, so only the cells within b < R
    count; 0 without a map. ``p_i`` (N, 2); ``bump_params`` (a, b, p).
    """
    if obstacles is None:
        return np.zeros(len(p_i))
    a, b, p = bump_params
    d = obstacles.clearance(p_i)
    far = d >= b
    s = 0.5 * np.where(far, b, d) ** 2
    return np.where(far, 0.0, collision(s, 0.5 * b * b, a, b, p))


def obstacle_force(p_i, obstacles, bump_params):
    """Return d beta_o / d p_i = beta'(s_o) d grad d (M15), (N, 2); 0 without a map or beyond b."""
    if obstacles is None:
        return np.zeros((len(p_i), 2))
    a, b, p = bump_params
    d = obstacles.clearance(p_i)
    far = d >= b
    dd = np.where(far, b, d)
    bp = np.where(far, 0.0, collision_derivative(0.5 * dd * dd, 0.5 * b * b, a, b, p))
    return (bp * dd)[:, None] * obstacles.gradient(p_i)


def body_collision_force(q, nbrs, bump_params, body, wheelbase):
    """
    Return the barrier (M3) on the covers' gap (M22) as a force along the car, (N, 2).

    g_ij = ||C_i - C_j|| - 2 rho, s = g^2 / 2; returns F (N, 2) with F . e(theta) = dbeta/dt
    per unit speed along robot i's own motion (``along_centre``). ``q`` (N, >=4).
    """
    a, b, p = bump_params
    centre = body.centres(q[:, :3])
    d = centre[:, None, :] - body.centres(nbrs.poses)
    dist = np.maximum(np.hypot(d[..., 0], d[..., 1]), 1e-12)
    gap = np.maximum(dist - 2.0 * body.radius_cover, 1e-3)
    s = np.where(nbrs.mask, 0.5 * gap * gap, b * b)
    bp = np.where(nbrs.mask, collision_derivative(s, np.inf, a, b, p), 0.0)
    return along_centre(np.einsum('nk,nkc->nc', bp * gap / dist, d), q, body, wheelbase)


def body_obstacle_force(q, obstacles, bump_params, body, wheelbase):
    """(M15) on the clearance of the body's cover, d_i - rho, as a force along the car."""
    if obstacles is None:
        return np.zeros((len(q), 2))
    a, b, p = bump_params
    centre = body.centres(q[:, :3])
    d = obstacles.clearance(centre) - body.radius_cover
    far = d >= b
    dd = np.where(far, b, np.maximum(d, 1e-3))
    bp = np.where(far, 0.0, collision_derivative(0.5 * dd * dd, 0.5 * b * b, a, b, p))
    return along_centre((bp * dd)[:, None] * obstacles.gradient(centre), q, body, wheelbase)


def along_centre(grad, q, body, wheelbase):
    """
    Return F (N, 2) with F . e(theta) = grad . (e(theta) + k R(theta) J c) (M22).

    ``grad`` (N, 2) the gradient of a potential at the cover centres C = p + R(theta) c;
    dC/dt = V (e(theta) + k R(theta) J c), k = tan(phi) / d, so F . e(theta) is its rate per
    unit speed, in either driving direction.
    """
    th, k = q[:, 2], np.tan(q[:, 3]) / wheelbase
    cx, cy = body.centre
    rjc = np.column_stack([-np.cos(th) * cy - np.sin(th) * cx, -np.sin(th) * cy + np.cos(th) * cx])
    extra = k * np.sum(grad * rjc, axis=1)
    return grad + extra[:, None] * np.column_stack([np.cos(th), np.sin(th)])


def total_potential(q, q_f, s_goal_matrix, bump_params, adjacency):
    """
    Phi = sum_i (gamma_i + 0.5 sum_{j in N_i} beta_ij) (eq. 8).

    ``q`` (N, 4), ``q_f`` (N, 4), ``s_goal_matrix`` (N, N) the s_f of each pair,
    ``adjacency`` (N, N) bool: j is sensed by i.
    """
    a, b, p = bump_params
    s = half_square(q[:, None, :2] - q[None, :, :2])
    off = adjacency & ~np.eye(len(q), dtype=bool)
    s = np.where(off, s, 1.0)
    beta = np.where(off, collision(s, s_goal_matrix, a, b, p), 0.0)
    return float(np.sum(goal_potential(q, q_f)) + 0.5 * np.sum(beta))


def gradient(q, q_f, nbrs, bump_params):
    """Omega_i = (q_i - q_if) + sum_j beta'_ij (p_i - p_j), collision in x, y only (eq. 21)."""
    omega = _goal_error(q, q_f)
    omega[:, :2] += collision_force(q[:, :2], nbrs, bump_params)
    return omega
