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
The polar pose law of math S4.3 (design A), as pieces the hybrid `pose` law drives with.

Goal potential in polar form (Aicardi et al. 1995) toward a target pose:
gamma = lam e^2/2 + (alpha^2 + hh vth^2)/2, e the distance to the target, vth the
direction robot -> target relative to the target heading, alpha = vth - th~. A robot
that drives in reverse (sigma = -1) is the same law applied to the reversed car
(th + pi, -V, -phi).
"""
from dataclasses import dataclass

import numpy as np

from ..core.potentials import bump, half_square, wrap_angle

LAM, K, HH, EPS, K_R, DELTA = 0.25, 4.0, 20.0, 0.05, 2.0, 0.5


@dataclass
class Polar:
    """Polar coordinates of each robot (in its driving frame) relative to its target."""

    e: np.ndarray
    alpha: np.ndarray
    vth: np.ndarray
    th: np.ndarray      # heading of the driving frame (th, or th + pi in reverse)
    phi: np.ndarray     # steering angle in the driving frame


def polar(q, target, sigma):
    flip = np.where(sigma < 0, np.pi, 0.0)
    th = wrap_angle(q[:, 2] + flip)
    dx, dy = target[:, 0] - q[:, 0], target[:, 1] - q[:, 1]
    bearing = np.arctan2(dy, dx)
    return Polar(np.hypot(dx, dy), wrap_angle(bearing - th),
                 wrap_angle(bearing - target[:, 2] - flip), th, sigma * q[:, 3])


def speed_function(g, force, wheelbase):
    """S = dPhi/dp . (cos th, sin th) + dPhi/dth tan(phi)/d in the driving frame (S4.3)."""
    ee = np.maximum(g.e, 1e-9)
    return (-LAM * g.e * np.cos(g.alpha) + (g.alpha + HH * g.vth) * np.sin(g.alpha) / ee
            - g.alpha * np.tan(g.phi) / wheelbase
            + force[:, 0] * np.cos(g.th) + force[:, 1] * np.sin(g.th))


def curvature(g, v, xy, others, radii):
    """
    Return the curvature kappa* = w* V / (V^2 + eps^2) of (M10).

    w* = k alpha + (V sin(alpha)/(e alpha)) (alpha + hh vth) - k_r sum_j w_j (sin b_j + delta),
    in the driving frame (math S4.3).
    """
    ee = np.maximum(g.e, 1e-9)
    turn = (K * g.alpha + v * np.sinc(g.alpha / np.pi) / ee * (g.alpha + HH * g.vth)
            - K_R * right_hand(xy, g.th, others, radii))
    return turn * v / (v * v + EPS ** 2)


def right_hand(xy, th, others, radii):
    """
    Return the right-hand rule's sum_j w_j (sin b_j + delta).

    b_j is the bearing of point j from the driving direction and
    w_j = h(||p_ij||^2/2; r_1, r_2) max(cos b_j, 0)^2 with ``radii`` (r_1, r_2) [m] (1.5, 2 for
    the reference car): neighbours (and the nearest obstacle point) are kept on the left.
    ``others`` has ``pos`` (N, K, 2) and ``mask`` (N, K), as Neighbours.
    """
    d = others.pos - xy[:, None, :]
    b = wrap_angle(np.arctan2(d[..., 1], d[..., 0]) - th[:, None])
    w = bump(half_square(d), *radii) * np.maximum(np.cos(b), 0.0) ** 2
    return np.sum(np.where(others.mask, w * (np.sin(b) + DELTA), 0.0), axis=1)
