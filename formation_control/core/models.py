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
The robot models a control loop drives: a state layout, its pose, and its integration.

A model maps between its state vector and the planar pose (x, y, theta) that
robots publish and sense, and integrates itself over a sampled-data interval.
"""
import numpy as np

from . import acceleration, dynamics
from .potentials import wrap_angle


class Car:
    """
    Bicycle model q = (x, y, theta, phi, v), inputs (V, omega) (eq. 23, M1c).

    The steering runs against a mechanical stop at +-phi_max. v is the speed the car drives
    at: without acceleration limits (``accel`` = ``decel`` = inf) the commanded V at once,
    else V reached at the rates of (M1c) (core/acceleration.py).
    """

    name = 'car'
    dim = 5

    def __init__(self, wheelbase, max_steering, accel=np.inf, decel=np.inf):
        self.wheelbase, self.max_steering = wheelbase, max_steering
        self.accel, self.decel = accel, decel

    @property
    def inertia(self):
        """Whether the car needs time to change its speed (a finite acceleration limit)."""
        return bool(np.isfinite(self.accel) or np.isfinite(self.decel))

    def advance(self, q, u, period, max_step):
        """``u`` held for ``period`` s (near-exact flow, sub-intervals <= ``max_step``)."""
        if not self.inertia:
            out = dynamics.bicycle_flow(q, u, period, max_step, self.wheelbase,
                                        self.max_steering)
            out[:, 4] = u[:, 0]
            return out
        return self._advance_ramp(q, u, period, max_step)

    def _advance_ramp(self, q, u, period, max_step):
        """
        Return the flow with the speed ramping towards V (M1c), sub-interval by sub-interval.

        Each sub-interval (<= ``max_step``) drives its exact displacement at the mean speed.
        """
        steps = max(1, int(np.ceil(period / max_step - 1e-9)))
        h = period / steps
        v0 = q[:, 4]
        done = np.zeros(len(q))
        for k in range(1, steps + 1):
            v, s, _ = acceleration.ramp(v0, u[:, 0], k * h, self.accel, self.decel)
            mean = np.column_stack([(s - done) / h, u[:, 1]])
            q = dynamics.bicycle_flow(q, mean, h, max_step, self.wheelbase, self.max_steering)
            q[:, 4], done = v, s
        return q

    def initial(self, poses):
        poses = np.asarray(poses, dtype=float)
        return np.column_stack([poses[:, :3], np.zeros((len(poses), 2))])

    @staticmethod
    def pose(q):
        """(x, y, theta) with theta wrapped to (-pi, pi]."""
        return np.column_stack([q[:, :2], wrap_angle(q[:, 2])])

    @staticmethod
    def steering(q):
        return q[:, 3]

    @staticmethod
    def speed(q):
        """Return the speed v each car drives at, (N,)."""
        return q[:, 4]

    @staticmethod
    def configuration(q):
        """Return the state the laws act on, (x, y, theta, phi) of eq. (23), (N, 4)."""
        return q[:, :4]


class Chained:
    """n-state, 2-input chained system (eq. 9); position (z1, zn), slope z_{n-1} = tan(theta)."""

    name = 'chained'
    inertia = False

    def __init__(self, n):
        self.dim = n

    @staticmethod
    def advance(z, u, period, max_step):
        """``u`` held for ``period`` s, RK4 sub-steps <= ``max_step``."""
        return dynamics.hold(dynamics.chained, z, u, period, max_step, None)

    def initial(self, poses):
        poses = np.asarray(poses, dtype=float)
        z = np.zeros((len(poses), self.dim))
        z[:, 0], z[:, -1] = poses[:, 0], poses[:, 1]
        z[:, -2] = np.tan(poses[:, 2])
        return z

    @staticmethod
    def pose(z):
        return np.column_stack([z[:, 0], z[:, -1], np.arctan(z[:, -2])])

    @staticmethod
    def steering(z):
        return z[:, 1]

    @staticmethod
    def speed(z):
        """Unknown for a chained agent: nan."""
        return np.full(len(z), np.nan)

    @staticmethod
    def configuration(z):
        return z


def make(cfg):
    return (Car(cfg.wheelbase, cfg.max_steering, *cfg.acceleration_limits)
            if cfg.model == 'car' else Chained(cfg.chain_states))
