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
    """Return the configured formation for n robots (default cfg.num_robots)."""
    n = cfg.num_robots if n is None else n
    kind = cfg.formation
    if kind == 'polygon':
        return polygon(n, cfg.formation_radius)
    if kind == 'line':
        return line(n, cfg.formation_spacing)
    if kind == 'grid':
        return grid(n, cfg.formation_spacing)
    return from_list(n, cfg.formation_poses)
