"""The paper's law for the car, eq. (28), kept exactly for reproduction (SPEC S4.1)."""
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
