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

"""The chained-form law, eq. (20), for chained agents and for the car via eq. (25) (math S4.2)."""
import numpy as np

from .base import Law
from ..core.chained_form import car_inputs, rotate_to_goal_frame, to_chained
from ..core.potentials import collision_force


def chained_law(om, z, c):
    """u1 = -c psi(Om1 + sum_{k>=3} Om_k z_{k-1}), u2 = -c psi(Om2) (eq. 20)."""
    u1 = -c * np.tanh(om[:, 0] + np.sum(om[:, 2:] * z[:, 1:-1], axis=1))
    return np.column_stack([u1, -c * np.tanh(om[:, 1])])


class ChainedController(Law):
    """Eq. (20) on the car in its goal frame, or on an n-state chained agent."""

    name = 'chained'

    def __init__(self, cfg, n, ids=None, team_size=None):
        super().__init__(cfg, n, ids, team_size)
        self.clamped = np.zeros(n, dtype=int)         # inputs clamped, per robot

    def reset(self, states, goals, known_goals=None, rows=None):
        if rows is None:
            self.clamped = np.zeros_like(self.clamped)

    def __call__(self, t, x, goals, nbrs):
        cfg = self.cfg
        if cfg.model == 'car':
            return self._car(x, goals, nbrs)
        z_goal = np.zeros_like(x)
        z_goal[:, 0], z_goal[:, -1] = goals[:, 0], goals[:, 1]
        om = x - z_goal
        force = collision_force(np.column_stack([x[:, 0], x[:, -1]]), nbrs, cfg.bump)
        om[:, 0] += force[:, 0]
        om[:, -1] += force[:, 1]
        return chained_law(om, x, cfg.gain_c)

    def _car(self, q, goals, nbrs):
        cfg = self.cfg
        z = to_chained(q, goals, cfg.wheelbase)                                   # eq. (25)
        force = rotate_to_goal_frame(collision_force(q[:, :2], nbrs, cfg.bump), goals)
        om = z.copy()
        om[:, 0] += force[:, 0]
        om[:, 3] += force[:, 1]
        u = car_inputs(q, goals, chained_law(om, z, cfg.gain_c), cfg.wheelbase)
        bounded = np.clip(u, -cfg.gain_c, cfg.gain_c)  # V blows up as |th~| -> pi/2: clamp, count
        self.clamped += np.count_nonzero(bounded != u, axis=1)
        return bounded

    def stats(self, rows=slice(None)):
        return {'clamped_inputs': int(self.clamped[rows].sum())}
