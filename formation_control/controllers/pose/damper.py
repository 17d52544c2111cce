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
The `pose` law's chatter damper rho (M9): a robot whose speed keeps reversing slows down.

    rho <- rho / 2                            where V reverses (from at least chatter_speed)
    rho <- min(1, rho growth^(T / rho_sample)) elsewhere

and rho = 1 while an intruder is within the barrier's reach: a robot damped while rocking in
a crowd must not crawl while something that ignores the team runs into it.
"""
import numpy as np


class ChatterDamper:
    """
    rho (N,) of n robots and the speeds they last drove, ``last_v`` (N,).

    ``gains`` the law's gains, ``period`` T [s]; ``brakes``: the car brakes at a finite rate
    (M1c): then a reversal from below rest_speed is no chatter, the car rolls through rest.
    ``reach`` the barrier's outer radius b; ``first_intruder`` the least intruder id (the
    team's size).
    """

    def __init__(self, gains, n, period, brakes, reach, first_intruder):
        self.growth = gains.rho_growth ** (period / gains.rho_sample)
        self.chatter_speed = gains.rest_speed if brakes else 0.0
        self.reach, self.first_intruder = reach, first_intruder
        self.rho, self.last_v = np.ones(n), np.zeros(n)

    def reset(self, rows):
        """Undamp ``rows`` (N,) bool and forget their speed (new goals)."""
        self.rho = np.where(rows, 1.0, self.rho)
        self.last_v = np.where(rows, 0.0, self.last_v)

    def release(self, mask):
        """Undamp ``mask`` (N,) bool."""
        self.rho = np.where(mask, 1.0, self.rho)

    def heard(self, v):
        """Hear the speeds ``v`` (N,) applied."""
        self.last_v = v

    def __call__(self, v, q, nbrs):
        """Return the speeds ``v`` (N,) damped: rho v, rho taken one sample on."""
        alternate = (v * self.last_v < 0.0) & (np.abs(self.last_v) >= self.chatter_speed)
        self.rho = np.where(alternate, 0.5 * self.rho, np.minimum(1.0, self.growth * self.rho))
        self.rho = np.where(self._intruder_close(q, nbrs), 1.0, self.rho)
        return self.rho * v

    def _intruder_close(self, q, nbrs):
        """Return which robots sense an intruder within the barrier's reach b, (N,) bool."""
        gap = nbrs.pos - q[:, None, :2]
        close = np.hypot(gap[..., 0], gap[..., 1]) < self.reach
        return np.any(nbrs.mask & (nbrs.ids >= self.first_intruder) & close, axis=1)
