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
The `pose` law's step limiter mu (M9a): an input never carries S across zero within a hold.

Where the speed function S of the robot's mode would change sign within the hold the input
may act for, |V| is cut to the crossing (two secant steps, neighbours frozen). The hold is
the longest recent one, recent = max(dt, recent exp(-dt / hold_memory)), clipped to [T, H]:
a late tick on a loaded machine makes the limiter predict over longer holds for about
hold_memory seconds.
"""
import numpy as np

from ...core.dynamics import bicycle_flow


class StepLimiter:
    """
    mu of n robots, a car of ``wheelbase`` d and ``max_steering`` phi_max.

    ``period`` T and ``longest`` H [s], the control period and the longest hold;
    ``hold_memory`` [s]; ``step`` the integration sub-interval [s]. ``limited`` (N,) counts
    each robot's limited samples.
    """

    def __init__(self, n, period, longest, hold_memory, step, wheelbase, max_steering):
        self.period, self.longest, self.memory = period, longest, hold_memory
        self.step, self.wheelbase, self.max_steering = step, wheelbase, max_steering
        self.last_t, self.recent_hold = None, period
        self.limited = np.zeros(n, dtype=int)

    def observe(self, t):
        """Take the time since the last sample into the longest recent hold."""
        dt = self.period if self.last_t is None else max(0.0, t - self.last_t)
        self.last_t = t
        self.recent_hold = max(dt, self.recent_hold * np.exp(-dt / self.memory))

    def horizon(self, observed):
        """
        Return the hold it predicts over: the longest recent, in [T, H].

        T itself while the holds are T (to rounding: t_k - t_(k-1) differs from T by ulps),
        and always T unless the holds are ``observed`` (STAGE along planned paths, with or
        without a map; the polar STAGE observes none): there the longer horizon cost a
        four-robot team three of 100 seeds under late ticks (docs/controller.md, "Design
        choices").
        """
        if not observed or self.recent_hold <= self.period * (1.0 + 1e-6):
            return self.period
        return min(self.recent_hold, self.longest)

    def __call__(self, q, v, omega, s0, speed_function, observed):
        """
        Return mu (N,) for the inputs (``v``, ``omega``) (N,) at the states ``q`` (N, 4).

        ``s0`` (N,) S at ``q``; ``speed_function(q)`` S at other states; ``observed`` as in
        horizon.
        """
        horizon = self.horizon(observed)

        def s_at(m):
            u = np.column_stack([m * v, omega])
            return speed_function(bicycle_flow(q, u, horizon, self.step, self.wheelbase,
                                               self.max_steering))
        s1 = s_at(np.ones(len(q)))
        cross = s0 * s1 < 0.0
        if not np.any(cross):
            return np.ones(len(q))
        self.limited += cross
        lo, hi, s_lo, s_hi = np.zeros(len(q)), np.ones(len(q)), s0, s1
        m = hi
        for _ in range(2):
            m = np.clip(lo + (hi - lo) * s_lo / np.where(cross, s_lo - s_hi, 1.0), 0.0, 1.0)
            sm = s_at(m)
            keep_lo = sm * s_lo > 0.0
            lo, s_lo = np.where(keep_lo, m, lo), np.where(keep_lo, sm, s_lo)
            hi, s_hi = np.where(keep_lo, hi, m), np.where(keep_lo, s_hi, sm)
        return np.where(cross, m, 1.0)
