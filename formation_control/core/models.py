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
Robot models the simulator and the agent node can integrate.

A model maps between its state vector and the planar pose (x, y, theta) that
robots publish and sense, and integrates itself over a sampled-data interval.
"""
import numpy as np

from . import dynamics
from .potentials import wrap_angle


class Car:
    """
    Bicycle model q = (x, y, theta, phi), inputs (V, omega) (eq. 23).

    The steering runs against a mechanical stop at +-phi_max.
    """

    name = 'car'
    dim = 4

    def __init__(self, wheelbase, max_steering):
        self.wheelbase, self.max_steering = wheelbase, max_steering

    def advance(self, q, u, period, max_step):
        """``u`` held for ``period`` s (near-exact flow, sub-intervals <= ``max_step``)."""
        return dynamics.bicycle_flow(q, u, period, max_step, self.wheelbase, self.max_steering)

    def initial(self, poses):
        poses = np.asarray(poses, dtype=float)
        return np.column_stack([poses[:, :3], np.zeros(len(poses))])

    @staticmethod
    def pose(q):
        """(x, y, theta) with theta wrapped to (-pi, pi]."""
        return np.column_stack([q[:, :2], wrap_angle(q[:, 2])])

    @staticmethod
    def steering(q):
        return q[:, 3]


class Chained:
    """n-state, 2-input chained system (eq. 9); position (z1, zn), slope z_{n-1} = tan(theta)."""

    name = 'chained'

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


def make(cfg):
    return (Car(cfg.wheelbase, cfg.max_steering) if cfg.model == 'car'
            else Chained(cfg.chain_states))
