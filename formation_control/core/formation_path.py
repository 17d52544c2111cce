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
A moving formation's reference: the centre's path, smoothed, and each slot on it (math M24).

The centre's waypoints P_0 ... P_K (parameter ``formation_path``) are joined by straight
segments whose corners are rounded by arcs tangent to both (fillets). At corner k, turning
by delta_k, the fillet's tangent points lie t_k = min(L_(k-1), L_k) / 2 from the corner
(L the segments' lengths): the widest fillet that leaves every segment a straight part, of
radius rho_k = t_k / tan(|delta_k| / 2). The path is G1 (position and heading continuous),
its curvature piecewise constant, and it starts and ends on a straight part.

The centre drives it at ``speed`` v from the start time on and stops at its end. The
formation's shape is rigid in the path's frame (x along the tangent): slot i, at offset
(a_i, b_i), is p_i = c + R(th) (a_i, b_i); on a piece of curvature k its velocity is
v (1 - k b_i, k a_i) in that frame, so its heading is th + atan2(k a_i, 1 - k b_i) (the
path's on straight parts and at the end), its speed v |(1 - k b_i, k a_i)| and its turn
rate k v. Pieces are rows (x0, y0, th0, k, length) as tracking.py's stretches.
"""
import math

import numpy as np

from . import reeds_shepp
from .params import ConfigError
from .potentials import wrap_angle

SPEED_SHARE = 0.8     # a slot's speed at most this share of gain_c: the rest corrects errors


def waypoints_of(flat):
    """Return the waypoints (K + 1, 2) of ``formation_path`` [x0, y0, x1, y1, ...]."""
    values = np.asarray(flat, dtype=float).ravel()
    if values.size < 4 or values.size % 2 or not np.all(np.isfinite(values)):
        raise ConfigError(f"parameter 'formation_path' = {list(flat)} is invalid: allowed an "
                          'even number (at least 4) of finite metres [x0, y0, x1, y1, ...]')
    points = values.reshape(-1, 2)
    steps = np.hypot(*np.diff(points, axis=0).T)
    if np.any(steps < 1e-6):
        k = int(np.argmax(steps < 1e-6))
        raise ConfigError(f"parameter 'formation_path' is invalid: waypoints {k} and {k + 1} "
                          f'are the same point {_point(points[k])}; allowed distinct neighbours')
    return points


def _point(xy):
    return f'({float(xy[0]):g}, {float(xy[1]):g})'


def smooth(points):
    """
    Return the path through ``points`` (K + 1, 2) as pieces (P, 5): lines and fillets.

    Raises ConfigError where a corner turns back on itself (|delta| = 180 deg).
    """
    delta_xy = np.diff(points, axis=0)
    lengths = np.hypot(delta_xy[:, 0], delta_xy[:, 1])
    headings = np.arctan2(delta_xy[:, 1], delta_xy[:, 0])
    turns = wrap_angle(np.diff(headings))
    if np.any(np.abs(turns) > math.pi - 1e-6):
        k = int(np.argmax(np.abs(turns) > math.pi - 1e-6)) + 1
        raise ConfigError(f"parameter 'formation_path' is invalid: it turns back at waypoint "
                          f'{k} {_point(points[k])}; allowed corners below 180 deg')
    tangent = np.minimum(lengths[:-1], lengths[1:]) / 2.0          # per corner
    rows, pose = [], np.array([*points[0], headings[0]])
    before = np.concatenate([[0.0], tangent])                       # per segment: its start
    after = np.concatenate([tangent, [0.0]])                        # and its end
    for j, length in enumerate(lengths):
        pose = _append(rows, pose, 0.0, length - before[j] - after[j])
        if j < len(turns) and abs(turns[j]) > 1e-12:
            radius = tangent[j] / math.tan(abs(turns[j]) / 2.0)
            pose = _append(rows, pose, math.copysign(1.0 / radius, turns[j]),
                           radius * abs(turns[j]))
    return np.array(rows)


def _append(rows, pose, curvature, length):
    """Append a piece from ``pose`` (if it has length); return the pose at its end."""
    if length <= 1e-12:
        return pose
    rows.append([*pose, curvature, length])
    return reeds_shepp.drive(pose, curvature, length)


class FormationPath:
    """
    The centre's smoothed path (pieces (P, 5)), driven at ``speed`` [m/s] from ``start`` [s].

    ``ends`` (P + 1,): the arc length at each piece's start, and the path's length last.
    """

    def __init__(self, pieces, speed, start=0.0):
        self.pieces, self.speed, self.start = np.asarray(pieces, dtype=float), speed, start
        self.ends = np.concatenate([[0.0], np.cumsum(self.pieces[:, 4])])
        self.length = float(self.ends[-1])

    @classmethod
    def of(cls, flat, speed, start=0.0):
        """Return the path of ``formation_path`` ``flat`` at ``formation_speed``."""
        return cls(smooth(waypoints_of(flat)), speed, start)

    def centre(self, t):
        """Return the centre's pose (3,), the curvature there and whether it moves, at t."""
        s = min(max(self.speed * (t - self.start), 0.0), self.length)
        j = min(int(np.searchsorted(self.ends, s, side='right')) - 1, len(self.pieces) - 1)
        piece = self.pieces[j]
        pose = reeds_shepp.drive(piece[:3], piece[3], s - self.ends[j])
        return pose, float(piece[3]), s < self.length

    def slots(self, t, offsets):
        """
        Return the slots' poses (N, 3), speeds (N,) and turn rates (N,) at time t.

        ``offsets`` (N, 2): each slot's (a, b) in the path's frame (x along the tangent).
        """
        (x, y, th), k, moving = self.centre(t)
        a, b = np.asarray(offsets, dtype=float).T
        c, s = math.cos(th), math.sin(th)
        along, across = (1.0 - k * b, k * a) if moving else (np.ones_like(a), np.zeros_like(a))
        heading = wrap_angle(th + np.arctan2(across, along))
        poses = np.column_stack([x + c * a - s * b, y + s * a + c * b, heading])
        v = self.speed if moving else 0.0
        return poses, v * np.hypot(along, across), np.full(len(a), k * v)

    def end_slots(self, offsets):
        """Return the slots' poses (N, 3) where the centre stops: the final goals."""
        return self.slots(math.inf, offsets)[0]


def check(path, offsets, turning_radius, gain_c):
    """
    Refuse a path some slot cannot follow: ConfigError with one line, else return None.

    A slot may turn no tighter than reeds_shepp.PLAN_FACTOR times the car's ``turning_radius``
    (as planned paths, M18) and drive
    no faster than SPEED_SHARE ``gain_c``; the line names the turn and the smallest turn
    radius of the centre, or the largest formation_speed, that works.
    """
    a, b = np.asarray(offsets, dtype=float).T
    least = reeds_shepp.PLAN_FACTOR * turning_radius
    reach = np.sqrt(np.maximum(0.0, least ** 2 - a ** 2))
    factor = 1.0                                  # the fastest slot's speed / the centre's
    for x0, y0, _, k, _ in path.pieces:
        if k == 0.0:
            continue
        radius, side = 1.0 / abs(k), math.copysign(1.0, k)
        needed = float(np.max(side * b + reach))
        if radius < needed - 1e-9:
            raise ConfigError(
                f"parameter 'formation_path' is invalid: its turn from ({x0:.2f}, {y0:.2f}) has "
                f'radius {radius:.2f} m, where a slot would turn tighter than {least:.2f} m '
                f"({reeds_shepp.PLAN_FACTOR:g} x the car's turning radius); allowed turns of "
                f'radius >= {needed:.2f} m (waypoints farther apart, or gentler corners)')
        factor = max(factor, float(np.max(np.hypot(1.0 - k * b, k * a))))
    fastest = SPEED_SHARE * gain_c / factor
    if path.speed > fastest + 1e-9:
        raise ConfigError(
            f"parameter 'formation_speed' = {path.speed:g} is invalid: a slot would drive "
            f'{path.speed * factor:.2f} m/s on the turns, past {SPEED_SHARE:g} gain_c = '
            f'{SPEED_SHARE * gain_c:.2f} m/s; allowed <= {math.floor(fastest * 100) / 100:.2f}')
