"""Seeded initial poses of the paper's scenario (SPEC S5)."""
import numpy as np

from .params import ConfigError

MAX_TRIES = 100_000


def initial_poses(n, radius, min_separation, seed):
    """n poses: positions uniform in a disc (rejection sampling with pairwise separation
    >= min_separation), headings uniform in (-pi, pi]."""
    rng = np.random.default_rng(seed)
    pts = np.empty((0, 2))
    for _ in range(MAX_TRIES):
        p = rng.uniform(-radius, radius, 2)
        if p @ p > radius * radius:
            continue
        if len(pts) and np.min(np.hypot(*(pts - p).T)) < min_separation:
            continue
        pts = np.vstack([pts, p])
        if len(pts) == n:
            heading = np.pi - rng.uniform(0.0, 2.0 * np.pi, n)
            return np.column_stack([pts, heading])
    raise ConfigError(f'cannot place {n} robots {min_separation} m apart in a disc of radius '
                      f'{radius} m: increase init_radius or lower init_min_separation')


def from_config(cfg):
    """The configured start poses (N, 3): the given list, else the seeded scenario."""
    if cfg.initial_poses:
        return np.asarray(cfg.initial_poses, dtype=float).reshape(-1, 3)
    return initial_poses(cfg.num_robots, cfg.init_radius, cfg.init_min_separation, cfg.seed)
