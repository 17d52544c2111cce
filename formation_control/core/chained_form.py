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
The car in chained form, in its goal's frame (math S4.2, eq. 25).

(x~, y~) = R(-th_f) (p - p_f), th~ = wrap(th - th_f);
z = (x~, tan(phi) / (d cos^3 th~), tan th~, y~).
"""
import numpy as np

from .potentials import wrap_angle


def goal_frame(q, goal):
    """Position and heading of ``q`` (N, >=3) relative to ``goal`` (N, >=3)."""
    c, s = np.cos(goal[:, 2]), np.sin(goal[:, 2])
    dx, dy = q[:, 0] - goal[:, 0], q[:, 1] - goal[:, 1]
    return c * dx + s * dy, -s * dx + c * dy, wrap_angle(q[:, 2] - goal[:, 2])


def rotate_to_goal_frame(vec, goal):
    """Rotate world vectors (N, 2) by -th_f."""
    c, s = np.cos(goal[:, 2]), np.sin(goal[:, 2])
    return np.stack([c * vec[:, 0] + s * vec[:, 1], -s * vec[:, 0] + c * vec[:, 1]], axis=1)


def to_chained(q, goal, wheelbase):
    """Chained coordinates z (N, 4) of car states q = (x, y, th, phi) (eq. 25)."""
    xt, yt, tht = goal_frame(q, goal)
    ct = np.cos(tht)
    return np.stack([xt, np.tan(q[:, 3]) / (wheelbase * ct ** 3), np.tan(tht), yt], axis=1)


def car_inputs(q, goal, u, wheelbase):
    """
    (V, omega) that realise chained inputs u = (u1, u2) on the car (math S4.2).

    V = u1 / cos th~,
    omega = d cos^3(th~) cos^2(phi) u2 - 3 u1 sin(th~) sin^2(phi) / (d cos^2 th~).
    """
    _, _, tht = goal_frame(q, goal)
    ct, st = np.cos(tht), np.sin(tht)
    phi = q[:, 3]
    u1, u2 = u[:, 0], u[:, 1]
    v = u1 / ct
    w = (wheelbase * ct ** 3 * np.cos(phi) ** 2 * u2
         - 3.0 * u1 * st * np.sin(phi) ** 2 / (wheelbase * ct ** 2))
    return np.stack([v, w], axis=1)
