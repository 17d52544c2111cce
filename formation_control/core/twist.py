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
A car's input as a ROS velocity command, and odometry's yaw (math S1.1).

ROS drives a car-like robot with a twist, the forward speed v and the yaw rate w_z; a bicycle
steering controller (ros2_control's) turns it into a steering angle. With d the wheelbase:

    (M1a)  w_z = V tan(phi) / d,        phi = atan(d w_z / V)   (V != 0)

At standstill (|V| < STANDSTILL) the twist carries no steering: w_z = 0 whatever the wheels
should do. Arrays are (N,) per robot, angles in rad.
"""
import numpy as np

STANDSTILL = 1e-3    # m/s: below this speed a twist says nothing of the steering
CREEP = 1e-2         # m/s: the speed at which a car that must steer at rest creeps
STEER = 1e-2         # rad/s: a steering rate below this does not make a car creep


def yaw_rate(v, phi, wheelbase):
    """Return w_z of (M1a) for speeds ``v`` and steering angles ``phi``."""
    return np.asarray(v) * np.tan(phi) / wheelbase


def command(u, phi, period, wheelbase, phi_max):
    """
    Return the yaw rates w_z (N,) that send inputs ``u`` (N, 2), and the steering they leave.

    The steering is the one reached by the end of the ``period``, phi + omega T within
    +-``phi_max`` (M1a); at standstill (|V| < STANDSTILL) a twist cannot steer: phi stays.
    """
    moving = np.abs(u[:, 0]) >= STANDSTILL
    phi_next = np.where(moving, np.clip(phi + u[:, 1] * period, -phi_max, phi_max), phi)
    return yaw_rate(u[:, 0], phi_next, wheelbase), phi_next


def steering(v, w_z, wheelbase, phi_held, standstill):
    """
    Return the steering angle a twist (v, w_z) asks for (M1a).

    Where |v| < ``standstill`` the twist cannot say it: the steering stays at ``phi_held``.
    """
    v, w_z = np.asarray(v, dtype=float), np.asarray(w_z, dtype=float)
    moving = np.abs(v) >= standstill
    phi = np.arctan(wheelbase * w_z / np.where(moving, v, 1.0))
    return np.where(moving, phi, phi_held)


def creep(u, direction, parked):
    """
    Return inputs (N, 2) a twist can carry: a car asked to steer at rest creeps instead.

    Where |V| < STANDSTILL but |omega| >= STEER and the car is not ``parked`` (N,) bool (at
    its goal), V = CREEP in ``direction`` (N,) (+-1, the way the car last drove), so that the
    twist says the steering; elsewhere ``u`` as it is.
    """
    stuck = (np.abs(u[:, 0]) < STANDSTILL) & (np.abs(u[:, 1]) >= STEER) & ~parked
    return np.column_stack([np.where(stuck, CREEP * direction, u[:, 0]), u[:, 1]])


def blend(q, z, gain):
    """
    Return q's (x, y, theta) pulled towards the odometry ``z`` (N, 3) by ``gain`` (N,) (M1b).

    q (N, >=3) the predicted state; theta stays continuous (the yaw error is wrapped).
    """
    error = np.column_stack([z[:, :2] - q[:, :2], np.angle(np.exp(1j * (z[:, 2] - q[:, 2])))])
    return q[:, :3] + np.asarray(gain)[:, None] * error


def yaw_from_quaternion(x, y, z, w):
    """Return the yaw (rotation about z, in (-pi, pi]) of a unit quaternion (x, y, z, w)."""
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_from_yaw(theta):
    """Return (x, y, z, w) of the rotation by ``theta`` about z."""
    half = 0.5 * np.asarray(theta, dtype=float)
    return np.zeros_like(half), np.zeros_like(half), np.sin(half), np.cos(half)
