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
The equations of motion (math S1) and their integration over a held input.

A vector field is a function ``f(x, u, params) -> x'`` on (N, n) states and (N, 2)
inputs. ``hold`` integrates one sampled-data interval with the input held
constant (zero-order hold), in RK4 sub-steps of at most ``max_step``; the bicycle
has its own, near-exact ``bicycle_flow`` for the same interval.
"""
import functools
import math

import numpy as np


def bicycle(q, u, wheelbase):
    """Return (x', y', th', phi') = (V cos th, V sin th, V tan(phi) / d, omega) (eq. 23)."""
    v = u[:, 0]
    dq = np.empty_like(q)
    np.multiply(v, np.cos(q[:, 2]), out=dq[:, 0])
    np.multiply(v, np.sin(q[:, 2]), out=dq[:, 1])
    np.multiply(v, np.tan(q[:, 3]), out=dq[:, 2])
    dq[:, 2] /= wheelbase
    dq[:, 3] = u[:, 1]
    return dq


GAUSS_NODES, GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(3)


def bicycle_flow(q, u, period, max_step, wheelbase, phi_stop):
    """
    Integrate the bicycle (eq. 23) with (V, omega) held for ``period``.

    The steering runs against a stop at +-``phi_stop``: phi = clip(phi0 + omega t) and
    th = th0 + (V/d) int_0^t tan(phi) in closed form, x and y by 3-node Gauss-Legendre on
    sub-intervals <= ``max_step``, all sub-intervals in one vectorised pass.
    """
    t, weights = _quadrature(period, max_step)
    th = _heading(q, u, t, wheelbase, phi_stop)
    v = u[:, 0]
    out = np.empty_like(q)
    out[:, 0] = q[:, 0] + v * (np.cos(th[:, :-1]) @ weights)
    out[:, 1] = q[:, 1] + v * (np.sin(th[:, :-1]) @ weights)
    out[:, 2] = th[:, -1]
    out[:, 3] = np.clip(q[:, 3] + u[:, 1] * period, -phi_stop, phi_stop)
    return out


def _quadrature(period, max_step):
    """
    Return Gauss-Legendre nodes and weights for ``period``.

    The nodes lie on equal sub-intervals <= max_step, then ``period`` itself (1, M+1); the
    weights of the nodes (M,).
    """
    steps = max(1, math.ceil(period / max_step - 1e-9))
    h = period / steps
    nodes, weights = _unit_quadrature(steps)
    return np.append(nodes * h, period)[None, :], (0.5 * h) * weights


@functools.lru_cache(maxsize=None)
def _unit_quadrature(steps):
    """
    Return the nodes in units of one sub-interval and the tiled weights.

    For ``steps`` sub-intervals; cached by count, since an agent's held interval differs at
    every tick.
    """
    return (np.arange(steps)[:, None] + 0.5 * (GAUSS_NODES + 1.0)).ravel(), \
        np.tile(GAUSS_WEIGHTS, steps)


def _heading(q, u, t, wheelbase, phi_stop):
    """
    Return th at times t (1, M), as (N, M).

    int_0^t tan(phi0 + w s) ds = -log1p(cos(w t) - 1 - tan(phi0) sin(w t)) / w up to the stop
    (t tan(phi0) for w = 0), then tan(+-phi_stop) per second.
    """
    phi0, w = q[:, 3:4], u[:, 1:2]
    tan0 = np.tan(phi0)
    straight = w == 0.0
    ws = np.where(straight, 1.0, w)
    stop = np.where(w > 0.0, phi_stop, -phi_stop)
    t_stop = np.where(straight, np.inf, (stop - phi0) / ws)
    blocked = np.any(t_stop < t[0, -1])
    t_free = np.minimum(t, np.maximum(t_stop, 0.0)) if blocked else t
    integral = -np.log1p(-2.0 * np.sin(0.5 * ws * t_free) ** 2 - tan0 * np.sin(ws * t_free)) / ws
    if blocked:
        integral += np.tan(stop) * (t - t_free)
    integral = np.where(straight, t * tan0, integral)
    return q[:, 2:3] + u[:, 0:1] / wheelbase * integral


def chained(z, u, _params=None):
    """z1' = u1, z2' = u2, z_k' = z_{k-1} u1 for k = 3..n (eq. 1, 9)."""
    dz = np.empty_like(z)
    dz[:, 0] = u[:, 0]
    dz[:, 1] = u[:, 1]
    dz[:, 2:] = z[:, 1:-1] * u[:, :1]
    return dz


def rk4_step(f, x, u, dt, params):
    """One classical Runge-Kutta step of x' = f(x, u)."""
    k1 = f(x, u, params)
    k2 = f(x + 0.5 * dt * k1, u, params)
    k3 = f(x + 0.5 * dt * k2, u, params)
    k4 = f(x + dt * k3, u, params)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def hold(f, x, u, period, max_step, params):
    """Integrate ``period`` seconds with ``u`` held, in equal RK4 steps <= ``max_step``."""
    steps = max(1, math.ceil(period / max_step - 1e-9))
    dt = period / steps
    for _ in range(steps):
        x = rk4_step(f, x, u, dt, params)
    return x
