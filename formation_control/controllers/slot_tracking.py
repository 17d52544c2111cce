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
TRACK: each car follows its moving slot, the same barrier keeping it apart (math M25).

Symbols: the car at (x, y, th) with steering phi, wheelbase d; its slot r at (x_r, y_r, th_r)
driving at v_r with turn rate w_r, so curvature k_r = w_r / v_r (formation_path.slots). The
slot seen from the car, along and across its heading, its bearing and the heading error:

    e_h = cos th (x_r - x) + sin th (y_r - y),   e_n = -sin th (x_r - x) + cos th (y_r - y),
    b = atan2(e_n, e_h),   e_th = wrap(th_r - th),   lam = clip(|e| / D - 1, 0, 1)

Near its slot (lam = 0, within D) the car tracks it by Kanayama's law in curvature form,
its terms saturated, and its speed from the error along its heading, forwards or in
reverse (sigma = sign V: in reverse the heading term turns the other way); far from it
(lam = 1, from 2 D on) it drives forwards towards it; in between the two blend. With F the
barrier's push (minus its gradient, barrier.py) and h = (cos th, sin th):

    (M25a) kappa = clip((1 - lam) (k_r + k_n l tanh(e_n / l) + sigma k_th e_th)
                        + lam k_th b + kappa_max tanh(k_b h x F),  +-kappa_max)
    (M25b) V = c tanh((1 - lam) (atanh(v_r cos e_th / c) + g_a e_h)
                      + lam (atanh(v_r / c) + g_a |e|) + g_b h . F)

and phi_d = atan(d kappa), steered to by the actuator law of S4.3: |V|, |omega| <= c. On its
slot (e = 0, e_th = 0) V = v_r and kappa = k_r: the car drives the slot's curve. The barrier
turns a car away from a neighbour and slows or backs it, as it pushes. Gains in TrackGains.
Only the bounds are proved; the slot error and the capture are measured (controller.md).
The safety filter cuts V here as in every mode.
"""
from dataclasses import dataclass

import numpy as np

from .pose.mode_potential import steering_rate
from ..core.potentials import wrap_angle


@dataclass(frozen=True)
class TrackGains:
    reach: float = 1.0          # l [m]: the lateral pull saturates beyond this
    k_n: float = 1.0            # k_n [1/m^2]: curvature per metre across
    k_th: float = 2.0           # k_th [1/m]: curvature per radian of heading (2 sqrt(k_n))
    k_b: float = 1.0            # k_b: the barrier's turn per unit of its push
    g_a: float = 0.5            # g_a [1/m]: speed (in atanh units) per metre behind
    g_b: float = 0.5            # g_b: speed (atanh units) per unit of its push along h
    reverse_reach: float = 3.0  # D [m]: within D of its slot a car tracks it (and may
    #                             reverse to it), from 2 D on it drives forwards towards it
    k_phi: float = 4.0          # the steering actuator's gain (S4.3)


class SlotTracker:
    """(M25) for cars of ``wheelbase`` d, ``max_steering`` and input bound ``c``."""

    def __init__(self, cfg, barrier, gains=TrackGains()):
        self.c, self.d, self.phi_max = cfg.gain_c, cfg.wheelbase, cfg.max_steering
        self.kappa_max = np.tan(cfg.max_steering) / cfg.wheelbase
        self.horizon, self.barrier, self.gains = cfg.hold_horizon, barrier, gains

    def __call__(self, q, slots, speeds, rates, nbrs):
        """
        Return the inputs (N, 2), (V, omega), towards the slots.

        ``q`` (N, >= 4) the states (x, y, th, phi, ...); ``slots`` (N, 3), ``speeds`` and
        ``rates`` (N,) the slots' poses, speeds v_r >= 0 and turn rates w_r.
        """
        g, c = self.gains, self.c
        th = q[:, 2]
        h = np.column_stack([np.cos(th), np.sin(th)])
        rel = slots[:, :2] - q[:, :2]
        e_h = np.sum(h * rel, axis=1)
        e_n = h[:, 0] * rel[:, 1] - h[:, 1] * rel[:, 0]
        e_th = wrap_angle(slots[:, 2] - th)
        force = -self.barrier.force(q, nbrs)              # the barrier's push
        push, turn = np.sum(h * force, axis=1), h[:, 0] * force[:, 1] - h[:, 1] * force[:, 0]
        far = np.clip(np.hypot(e_h, e_n) / g.reverse_reach - 1.0, 0.0, 1.0)     # lambda
        bearing = np.arctan2(e_n, e_h)                    # of the slot, from the heading
        near_speed = np.arctanh(np.clip(speeds * np.cos(e_th) / c, -0.99, 0.99)) + g.g_a * e_h
        far_speed = np.arctanh(np.clip(speeds / c, 0.0, 0.99)) + g.g_a * np.hypot(e_h, e_n)
        v = c * np.tanh((1.0 - far) * near_speed + far * far_speed + g.g_b * push)   # (M25b)
        way = np.where(v < 0.0, -1.0, 1.0)
        k_r = np.divide(rates, speeds, out=np.zeros_like(rates), where=speeds > 0.0)
        near_turn = k_r + g.k_n * g.reach * np.tanh(e_n / g.reach) + way * g.k_th * e_th
        kappa = np.clip((1.0 - far) * near_turn + far * g.k_th * bearing
                        + self.kappa_max * np.tanh(g.k_b * turn), -self.kappa_max,
                        self.kappa_max)                                        # (M25a)
        phi_d = np.clip(np.arctan(self.d * kappa), -self.phi_max, self.phi_max)
        return np.column_stack([v, steering_rate(phi_d, q[:, 3], c, g.k_phi, self.horizon)])
