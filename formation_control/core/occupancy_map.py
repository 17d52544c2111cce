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
A nav2 / map_server map as obstacles: its occupied cells and their distance field.

The map is the usual pair: a YAML file (``image``, ``resolution``, ``origin`` = the pose of
the lower-left pixel, ``occupied_thresh``, ``free_thresh``, ``negate``, ``mode``) and its
image (PGM or PNG, colours averaged to grey). A pixel of value x in [0, 255] has the
occupancy p = (255 - x) / 255 (p = x / 255 with negate); p > occupied_thresh is occupied,
p < free_thresh free, anything between unknown. Obstacles are the occupied and the unknown
cells (what the map cannot vouch for is not driven through).

The distance field D (scipy's exact Euclidean distance transform, in metres) gives each cell
centre's distance to the nearest obstacle cell centre; ``clearance`` interpolates it
bilinearly and subtracts half a cell (centre to edge): the distance to the obstacle cells,
to within about one cell; ``gradient`` is the interpolant's gradient. The cost per query does
not depend on the map's size. Points are (N, 2) arrays of x, y in the map's frame; a map
without obstacles has clearance inf and gradient 0.
"""
import math
import os

import numpy as np

from .params import _read, ConfigError

REQUIRED = ('image', 'resolution', 'origin', 'occupied_thresh', 'free_thresh', 'negate')


def _yaml(path):
    import yaml
    data = _read('map', path, yaml.safe_load, 'YAML', yaml.YAMLError)
    if not isinstance(data, dict):
        raise ConfigError(f'map file {path}: expected a mapping with {", ".join(REQUIRED)}')
    missing = [k for k in REQUIRED if k not in data]
    if missing:
        raise ConfigError(f'map file {path}: missing {", ".join(missing)} (a nav2 map YAML '
                          f'has {", ".join(REQUIRED)})')
    return data


def _number(path, data, key, low, high):
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not low <= value <= high or not math.isfinite(value):
        raise ConfigError(f"map file {path}: '{key}' = {value!r} is invalid: allowed a number "
                          f'in [{low}, {high}]')
    return float(value)


def occupancy(grey, negate, occupied_thresh, free_thresh):
    """Return (occupied, free) bool images of grey values (H, W) in [0, 255]."""
    p = np.asarray(grey, dtype=float) / 255.0
    p = p if negate else 1.0 - p
    return p > occupied_thresh, p < free_thresh


OCCUPIED_PERCENT = 65      # an OccupancyGrid cell this occupied or more is an obstacle


class OccupancyMap:
    """Obstacle cells (H, W) bool, row 0 at the top, the lower-left pixel's corner at origin."""

    def __init__(self, obstacle, resolution, origin=(0.0, 0.0)):
        self.obstacle = np.asarray(obstacle, dtype=bool)
        self.resolution = float(resolution)
        self.origin = np.asarray(origin[:2], dtype=float)
        # D on a grid whose index (i, j) is column i, row from the bottom j
        grid = self.obstacle[::-1].T
        self.empty = not grid.any()
        from scipy import ndimage     # only with a map: its import costs ~0.1 s
        self.field = ndimage.distance_transform_edt(~grid) * self.resolution
        self._flat, self._last = self.field.ravel(), np.array(self.field.shape) - 1

    @classmethod
    def load(cls, path):
        """Read a nav2 map YAML and its image; a bad file or value is a ConfigError."""
        data = _yaml(path)
        resolution = _number(path, data, 'resolution', 1e-6, 1e3)
        occupied = _number(path, data, 'occupied_thresh', 0.0, 1.0)
        free = _number(path, data, 'free_thresh', 0.0, 1.0)
        origin = data['origin']
        if not (isinstance(origin, list) and len(origin) == 3
                and all(isinstance(v, (int, float)) and math.isfinite(v) for v in origin)):
            raise ConfigError(f"map file {path}: 'origin' = {origin!r} is invalid: allowed "
                              '[x, y, yaw], three numbers')
        if origin[2] != 0:
            raise ConfigError(f"map file {path}: 'origin' yaw = {origin[2]} is invalid: "
                              'allowed 0 (a rotated map is not supported)')
        if data.get('mode', 'trinary') != 'trinary':
            raise ConfigError(f"map file {path}: 'mode' = {data['mode']!r} is invalid: "
                              'allowed trinary')
        image = os.path.join(os.path.dirname(os.path.abspath(path)), str(data['image']))
        from PIL import Image, UnidentifiedImageError
        try:
            with Image.open(image) as img:
                grey = np.asarray(img.convert('RGB'), dtype=float).mean(axis=2)
        except (OSError, UnidentifiedImageError) as exc:
            raise ConfigError(f'map file {path}: image {image}: {exc}') from None
        occ, free_cells = occupancy(grey, bool(data['negate']), occupied, free)
        return cls(occ | ~free_cells, resolution, origin)

    @classmethod
    def from_grid(cls, data, width, height, resolution, origin):
        """
        Return the map of a ROS OccupancyGrid's fields; a bad grid is a ConfigError.

        ``data``: width x height values, row-major from the origin's row upwards, 0..100 the
        occupancy in percent, -1 unknown: cells of -1 or >= 65 (nav2's occupied_thresh) are
        obstacles, as in load.
        """
        values = np.asarray(data, dtype=np.int16)
        if width <= 0 or height <= 0 or values.size != width * height:
            raise ConfigError(f'map grid: {values.size} cells for {width} x {height}: allowed '
                              'width x height cells, both > 0')
        if not (math.isfinite(resolution) and resolution > 0.0):
            raise ConfigError(f'map grid: resolution = {resolution} is invalid: allowed > 0')
        if not all(math.isfinite(v) for v in origin):
            raise ConfigError(f'map grid: origin = {tuple(origin)} is invalid: allowed finite')
        grid = values.reshape(height, width)
        return cls(((grid < 0) | (grid >= OCCUPIED_PERCENT))[::-1], resolution, origin)

    def to_grid(self):
        """Return (data, width, height) of an OccupancyGrid: 100 obstacle, 0 free, rows up."""
        rows, cols = self.obstacle.shape
        return (np.where(self.obstacle[::-1], 100, 0).astype(np.int8).ravel(), cols, rows)

    def extent(self):
        """Return (left, right, bottom, top) [m] of the map, as matplotlib's imshow takes it."""
        rows, cols = self.obstacle.shape
        x0, y0 = self.origin
        return x0, x0 + cols * self.resolution, y0, y0 + rows * self.resolution

    def _cell(self, xy):
        """Return continuous grid coordinates (N, 2) of points: cell centres at integers."""
        return (np.asarray(xy, dtype=float) - self.origin) / self.resolution - 0.5

    def _bilinear(self, xy):
        """Return the fractions (N, 2) and D at the four cells round each point, (N,) each."""
        hi = self._last
        u = np.minimum(np.maximum(self._cell(xy), 0.0), hi)   # np.clip, without its checks
        i0 = np.minimum(np.floor(u).astype(int), np.maximum(hi - 1, 0))
        i1 = np.minimum(i0 + 1, hi)
        cols = self.field.shape[1]
        row0, row1 = i0[:, 0] * cols, i1[:, 0] * cols
        d = self._flat
        return (u - i0, d[row0 + i0[:, 1]], d[row1 + i0[:, 1]], d[row0 + i1[:, 1]],
                d[row1 + i1[:, 1]])

    def clearance(self, xy):
        """Return the distance [m] from each point (N, 2) to the obstacle cells."""
        if self.empty:
            return np.full(len(xy), np.inf)
        f, d00, d10, d01, d11 = self._bilinear(xy)
        fx, fy = f[:, 0], f[:, 1]
        d = (d00 * (1 - fx) * (1 - fy) + d10 * fx * (1 - fy) + d01 * (1 - fx) * fy
             + d11 * fx * fy)
        return np.maximum(d - 0.5 * self.resolution, 0.0)

    def gradient(self, xy):
        """Return d clearance / d(x, y), (N, 2): the bilinear interpolant's slope."""
        if self.empty:
            return np.zeros((len(xy), 2))
        f, d00, d10, d01, d11 = self._bilinear(xy)
        fx, fy = f[:, 0], f[:, 1]
        gx = ((d10 - d00) * (1 - fy) + (d11 - d01) * fy) / self.resolution
        gy = ((d01 - d00) * (1 - fx) + (d11 - d10) * fx) / self.resolution
        return np.column_stack([gx, gy])

    def nearest_point(self, xy, clearance):
        """Return the nearest obstacle point (N, 2) of each point, given its clearance (N,)."""
        g = self.gradient(xy)
        unit = g / np.maximum(np.hypot(g[:, 0], g[:, 1]), 1e-12)[:, None]
        return np.asarray(xy, dtype=float) - clearance[:, None] * unit


def of_config(cfg):
    """Return the OccupancyMap of a configuration's ``map`` file, or None without one."""
    return OccupancyMap.load(cfg.map) if cfg.map else None
