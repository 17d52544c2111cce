"""The `pose` law, starting design A of SPEC S4.3: polar goal potential, speed lemma, steering.

V comes from the speed lemma, so Phi cannot increase whatever the steering;
steering turns the car toward a pose (Aicardi et al. 1995) with a right-hand
rule around neighbours; each robot drives forwards or in reverse, fixed at reset.
"""
import numpy as np

from ..potentials import bump, collision_force, wrap_angle

GAINS = {"lam": 0.25, "k": 4.0, "hh": 20.0, "k_phi": 4.0, "eps": 0.05, "k_r": 2.0, "delta": 0.5}
RIGHT_HAND = (1.5, 2.0)  # bump radii [m] of the right-hand-rule weight w_j


class PoseController:
    """Design A of SPEC S4.3, vectorised over robots."""

    name = "pose"

    def __init__(self, cfg, n, **gains):
        self.cfg = cfg
        self.g = {**GAINS, **gains}
        self.sigma = np.ones(n)

    def reset(self, q, goals):
        """Drive direction: forwards if behind the goal line, else in reverse (SPEC S4.3)."""
        along = (np.cos(goals[:, 2]) * (q[:, 0] - goals[:, 0])
                 + np.sin(goals[:, 2]) * (q[:, 1] - goals[:, 1]))
        self.sigma = np.where(along < 0.0, 1.0, -1.0)

    def __call__(self, t, q, goals, nbrs):
        cfg, g, sig = self.cfg, self.g, self.sigma
        flip = np.where(sig < 0, np.pi, 0.0)          # the reversed car: th + pi, -V, -phi
        th = wrap_angle(q[:, 2] + flip)
        phi = sig * q[:, 3]
        dx, dy = goals[:, 0] - q[:, 0], goals[:, 1] - q[:, 1]
        e = np.hypot(dx, dy)
        ee = np.maximum(e, 1e-9)
        bearing = np.arctan2(dy, dx)
        vth = wrap_angle(bearing - goals[:, 2] - flip)
        alpha = wrap_angle(bearing - th)
        force = collision_force(q[:, :2], nbrs, cfg.bump)
        s = (-g["lam"] * e * np.cos(alpha) + (alpha + g["hh"] * vth) * np.sin(alpha) / ee
             - alpha * np.tan(phi) / cfg.wheelbase
             + force[:, 0] * np.cos(th) + force[:, 1] * np.sin(th))
        v = -cfg.gain_c * np.tanh(s)                                      # speed lemma, S4.3
        turn = (g["k"] * alpha + v * np.sinc(alpha / np.pi) / ee * (alpha + g["hh"] * vth)
                - g["k_r"] * self._right_hand(q, th, nbrs))
        kappa = turn * v / (v * v + g["eps"] ** 2)
        phi_max = cfg.max_steering
        phi_d = phi_max * np.tanh(np.arctan(cfg.wheelbase * kappa) / phi_max)
        omega = cfg.gain_c * np.tanh(g["k_phi"] * (sig * phi_d - q[:, 3]))
        return np.column_stack([sig * v, omega])

    def _right_hand(self, q, th, nbrs):
        """sum_j w_j (sin b_j + delta), b_j the bearing of j from the direction of motion."""
        d = nbrs.pos - q[:, None, :2]
        b = wrap_angle(np.arctan2(d[..., 1], d[..., 0]) - th[:, None])
        w = bump(0.5 * np.sum(d * d, axis=-1), *RIGHT_HAND) * np.maximum(np.cos(b), 0.0) ** 2
        w = np.where(nbrs.mask, w, 0.0)
        return np.sum(w * (np.sin(b) + self.g["delta"]), axis=1)

    def stats(self):
        return {}
