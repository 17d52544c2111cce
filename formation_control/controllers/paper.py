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

"""The paper's law for the car, eq. (28), kept exactly for reproduction (math S4.1)."""
import numpy as np

from .base import Law
from ..core.potentials import gradient


class PaperController(Law):
    """V = -c psi(S), omega = -c psi(Omega_4), S = Om1 cos th + Om2 sin th + Om3 tan(phi)/d."""

    name = 'paper'

    def __call__(self, t, q, goals, nbrs):
        c, d = self.cfg.gain_c, self.cfg.wheelbase
        q_f = np.column_stack([goals[:, :3], np.zeros(len(goals))])
        om = gradient(q, q_f, nbrs, self.cfg.bump)                               # eq. (21)
        s = (om[:, 0] * np.cos(q[:, 2]) + om[:, 1] * np.sin(q[:, 2])
             + om[:, 2] * np.tan(q[:, 3]) / d)
        return np.column_stack([-c * np.tanh(s), -c * np.tanh(om[:, 3])])        # eq. (28)
