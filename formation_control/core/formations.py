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

"""Goal formations: rows (x, y, theta) of goal poses, one per robot."""
import math

import numpy as np

from .metrics import closest_pair, COLLISION_DISTANCE
from .params import ConfigError
from .potentials import wrap_angle


def polygon(n, radius):
    """x_f = R_f sin(2 pi i/N), y_f = R_f cos(2 pi i/N), th_f = 2 pi i/N (math S5)."""
    a = 2.0 * np.pi * np.arange(n) / n
    return np.column_stack([radius * np.sin(a), radius * np.cos(a), wrap_angle(a)])


def line(n, spacing):
    """Place a row along x, centred on the origin, every robot facing +y."""
    x = (np.arange(n) - (n - 1) / 2.0) * spacing
    return np.column_stack([x, np.zeros(n), np.full(n, np.pi / 2)])


def grid(n, spacing):
    """Place a near-square grid, row by row, centred on the origin, facing +y."""
    cols = math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    i = np.arange(n)
    x = (i % cols - (cols - 1) / 2.0) * spacing
    y = ((rows - 1) / 2.0 - i // cols) * spacing
    return np.column_stack([x, y, np.full(n, np.pi / 2)])


def from_list(n, flat):
    """Return the first n poses of a flattened [x0, y0, th0, x1, ...] list."""
    poses = np.asarray(flat, dtype=float).reshape(-1, 3)
    if len(poses) < n:
        raise ConfigError(f'formation_poses has {len(poses)} poses: allowed at least {n}')
    poses = poses[:n].copy()
    poses[:, 2] = wrap_angle(poses[:, 2])
    return poses


def make(cfg, n=None):
    """
    Return the configured formation for n robots (default cfg.num_robots).

    Raises ConfigError for a formation that cannot be reached (``goal_spacing``).
    """
    n = cfg.num_robots if n is None else n
    kind = cfg.formation
    if kind == 'polygon':
        goals = polygon(n, cfg.formation_radius)
    elif kind in ('line', 'grid'):
        goals = (line if kind == 'line' else grid)(n, cfg.formation_spacing)
    else:
        goals = from_list(n, cfg.formation_poses)
    _check_reachable(goals, cfg)
    return goals


def goal_spacing(cfg):
    """
    Return the smallest distance two goals may have for the configured law, and why (S6).

    The `pose` law's barrier h(s)/s^2 (s_f = infinity) pushes two robots apart while they
    are closer than bump_b: a robot with a goal that close to another cannot rest at it. With
    a body the barrier is on the covers' gap (M22), so the axles need bump_b + 2 rho_c + 2 |c|
    (any headings). The paper's and the chained law use the goals' own distance s_f, where
    their collision potential vanishes; for them only the collision distance bounds the
    spacing (with a body: between bodies at any headings, plus twice its reach).
    """
    body = cfg.body
    if cfg.controller == 'pose':
        if body.is_point:
            return cfg.bump_b, 'the barrier reach bump_b of the pose law'
        extra = body.cover_span
        return cfg.bump_b + extra, (f'the barrier reach bump_b of the pose law between the '
                                    f"bodies' covers, plus {extra:.4g} m of 'footprint'")
    if body.is_point:
        return COLLISION_DISTANCE, 'the collision distance'
    return (COLLISION_DISTANCE + 2.0 * body.reach,
            f"the collision distance plus twice the reach of 'footprint', {body.reach:.3f} m")


def _check_reachable(goals, cfg):
    if len(goals) < 2:
        return
    need, why = goal_spacing(cfg)
    i, j, gap = closest_pair(goals[:, :2])
    if gap >= need:
        return
    n = len(goals)
    closer = f'goals {i} and {j} are {gap:.3f} m apart, closer than {need:g} m ({why})'
    if cfg.formation == 'polygon':
        smallest = math.ceil(1e3 * need / (2.0 * math.sin(math.pi / n))) / 1e3   # rounded up
        raise ConfigError(f"parameter 'formation_radius' = {cfg.formation_radius:g} is invalid "
                          f'for {n} robots: {closer}; allowed >= {smallest:.3f}')
    if cfg.formation in ('line', 'grid'):
        smallest = math.ceil(1e3 * need - 1e-9) / 1e3                           # rounded up
        raise ConfigError(f"parameter 'formation_spacing' = {cfg.formation_spacing:g} is "
                          f'invalid for a {cfg.formation}: {closer}; allowed >= {smallest:g}')
    raise ConfigError(f"parameter 'formation_poses' is invalid: {closer}; allowed goals at "
                      f'least {need:g} m apart')
