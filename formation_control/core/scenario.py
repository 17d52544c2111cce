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

"""Seeded initial poses of the paper's scenario (math S5)."""
import numpy as np

from .params import ConfigError

MAX_TRIES = 100_000


def initial_poses(n, radius, min_separation, seed):
    """
    Draw n start poses.

    Positions uniform in a disc (rejection sampling with pairwise separation
    >= min_separation), headings uniform in (-pi, pi].
    """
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
    """
    Return the configured start poses (N, 3): the given list, else the seeded scenario.

    Raises ConfigError for two starts whose bodies are closer than collision_distance. The
    seeded scenario places axles init_min_separation apart at any headings, so that needs
    at least twice the body's reach more (docs/math.md, Bodies).
    """
    body, distance = cfg.body, cfg.collision_distance
    least = distance + 2.0 * body.reach
    if cfg.init_min_separation < least:
        why = ('the collision distance' if body.is_point else
               f"collision_distance + 2 x the reach of the body of 'footprint' / "
               f"'robot_radius', {body.reach:.3f} m")
        raise ConfigError(f"parameter 'init_min_separation' = {cfg.init_min_separation:g} is "
                          f'invalid: allowed >= {least:.4g} ({why})')
    if not cfg.initial_poses:
        return initial_poses(cfg.num_robots, cfg.init_radius, cfg.init_min_separation,
                             cfg.seed)
    poses = np.asarray(cfg.initial_poses, dtype=float).reshape(-1, 3)
    i, j = np.triu_indices(len(poses), 1)
    gaps = body.gaps(poses[i], poses[j])
    k = int(np.argmin(gaps))
    if gaps[k] < distance:
        what = 'apart' if body.is_point else "apart, body to body ('footprint')"
        raise ConfigError(f"parameter 'initial_poses' is invalid: robots {i[k]} and {j[k]} start "
                          f'{gaps[k]:.3f} m {what}; allowed starts at least {distance:g} m '
                          'apart (collision_distance)')
    return poses
