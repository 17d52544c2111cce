"""Robot models and their fixed-step RK4 integration under held inputs (SPEC S1).

A model is a function ``f(x, u, params) -> x'`` on (N, n) states and (N, 2)
inputs. ``hold`` integrates one sampled-data interval with the input held
constant (zero-order hold), in RK4 sub-steps of at most ``max_step``.
"""
import math

import numpy as np


def bicycle(q, u, wheelbase):
    """x' = V cos th, y' = V sin th, th' = V tan(phi) / d, phi' = omega (eq. 23)."""
    v = u[:, 0]
    dq = np.empty_like(q)
    np.multiply(v, np.cos(q[:, 2]), out=dq[:, 0])
    np.multiply(v, np.sin(q[:, 2]), out=dq[:, 1])
    np.multiply(v, np.tan(q[:, 3]), out=dq[:, 2])
    dq[:, 2] /= wheelbase
    dq[:, 3] = u[:, 1]
    return dq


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
