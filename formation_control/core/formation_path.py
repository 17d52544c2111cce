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
formation's shape is rigid in the path's own (Frenet) frame: slot i, at offset (a_i, b_i),
sits a_i along the path from the centre and b_i to its left, p_i = P(s + a_i) + b_i n(s + a_i)
(the path continued straight past both ends), heading the path's th(s + a_i). On a piece of
curvature k its speed is v (1 - k b_i) and its turn rate k v: every slot drives a parallel
curve of the path, G1 like it. (The rigid shape p_i = c + R(th) (a_i, b_i) would turn a slot
off the centre's tangent by atan(k a_i) wherever the curvature jumps: no car follows that.)
At the end the slots are the shape itself turned to the last heading. Pieces are rows
(x0, y0, th0, k, length) as tracking.py's stretches.
"""
import math

import numpy as np

from . import formations, reeds_shepp
from .metrics import closest_pair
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

    def arc_length(self, t):
        """Return the centre's arc length s(t) along the path and whether it still moves."""
        s = min(max(self.speed * (t - self.start), 0.0), self.length)
        return s, s < self.length

    def moving(self, t):
        """Tell whether the centre drives at time t: set off, and not yet at the end."""
        return self.start <= t and self.arc_length(t)[1]

    def at(self, s):
        """
        Return the poses (M, 3) and curvatures (M,) at arc lengths ``s`` (M,).

        Past either end the path runs on straight (its first and last pieces are straight).
        """
        s = np.asarray(s, dtype=float)
        j = np.clip(np.searchsorted(self.ends, s, side='right') - 1, 0, len(self.pieces) - 1)
        piece = self.pieces[j]
        return reeds_shepp.drive(piece[:, :3], piece[:, 3], s - self.ends[j]), piece[:, 3]

    def centre(self, t):
        """Return the centre's pose (3,), the curvature there and whether it moves, at t."""
        s, moving = self.arc_length(t)
        poses, k = self.at([s])
        return poses[0], float(k[0]), moving

    def slots(self, t, offsets):
        """
        Return the slots' poses (N, 3), speeds (N,) and turn rates (N,) at time t.

        ``offsets`` (N, 2): each slot's (a, b) in the path's frame (a along it, b to its
        left). Once the centre stands still these are end_slots, at rest.
        """
        s, moving = self.arc_length(t)
        a, b = np.asarray(offsets, dtype=float).T
        if not moving:
            return self.end_slots(offsets), np.zeros(len(a)), np.zeros(len(a))
        poses, k = self.at(s + a)
        normal = np.column_stack([-np.sin(poses[:, 2]), np.cos(poses[:, 2])])
        poses[:, :2] += b[:, None] * normal
        return poses, self.speed * (1.0 - k * b), k * self.speed

    def end_slots(self, offsets):
        """Return the slots' poses (N, 3) where the centre stops: the shape at the last pose."""
        (x, y, th), a, b = self.at([self.length])[0][0], *np.asarray(offsets, dtype=float).T
        c, s = math.cos(th), math.sin(th)
        return np.column_stack([x + c * a - s * b, y + s * a + c * b, np.full(len(a), th)])

    def offsets_of(self, goals):
        """Return the offsets (N, 2) whose end_slots are ``goals`` (N, >= 2)' positions."""
        (x, y, th), rel = self.at([self.length])[0][0], np.asarray(goals, dtype=float)[:, :2]
        dx, dy = rel[:, 0] - x, rel[:, 1] - y
        c, s = math.cos(th), math.sin(th)
        return np.column_stack([c * dx + s * dy, -s * dx + c * dy])

    def polyline(self, step=0.2):
        """Return the centre's path as points (M, 2) at most ``step`` m apart, both ends in."""
        count = max(2, int(math.ceil(self.length / step)) + 1)
        return self.at(np.linspace(0.0, self.length, count))[0][:, :2]

    def trace(self, times, offsets):
        """Return the slots (T, N, 3) at ``times`` (T,) and whether the centre moves (T,)."""
        moving = np.array([self.moving(t) for t in times])
        return np.array([self.slots(t, offsets)[0] for t in times]), moving

    def closest_slots(self, offsets, step=0.5):
        """
        Return the least distance [m] between two slots anywhere on the path, and where.

        Sampled every ``step`` m of the centre's way, its end included: (gap, i, j, s).
        """
        best = (math.inf, 0, 1, 0.0)
        for s in [*np.arange(0.0, self.length, step), self.length]:
            t = self.start + s / self.speed if s < self.length else math.inf
            i, j, gap = closest_pair(self.slots(t, offsets)[0][:, :2])
            best = min(best, (gap, i, j, s))
        return best


def check(path, offsets, turning_radius, gain_c, spacing=(0.0, '')):
    """
    Refuse a path some slot cannot follow: ConfigError with one line, else return None.

    A slot may turn no tighter than reeds_shepp.PLAN_FACTOR times the car's ``turning_radius``
    (as planned paths, M18), drive no faster than SPEED_SHARE ``gain_c`` and come no closer
    to another than ``spacing`` (the least distance and why, formations.goal_spacing). The
    line names the turn and the smallest radius of the centre's turn, the largest
    formation_speed, or the two slots, that works.
    """
    b = np.asarray(offsets, dtype=float)[:, 1]
    least = reeds_shepp.PLAN_FACTOR * turning_radius
    factor = 1.0                                  # the fastest slot's speed / the centre's
    for x0, y0, _, k, _ in path.pieces:
        if k == 0.0:
            continue
        needed = least + float(np.max(math.copysign(1.0, k) * b))
        if 1.0 / abs(k) < needed - 1e-9:
            raise ConfigError(
                f"parameter 'formation_path' is invalid: its turn from ({x0:.2f}, {y0:.2f}) has "
                f'radius {1.0 / abs(k):.2f} m, where a slot would turn tighter than {least:.2f} m '
                f"({reeds_shepp.PLAN_FACTOR:g} x the car's turning radius); allowed turns of "
                f'radius >= {needed:.2f} m (waypoints farther apart, or gentler corners)')
        factor = max(factor, float(np.max(1.0 - k * b)))
    fastest = SPEED_SHARE * gain_c / factor
    if path.speed > fastest + 1e-9:
        raise ConfigError(
            f"parameter 'formation_speed' = {path.speed:g} is invalid: a slot would drive "
            f'{path.speed * factor:.2f} m/s on the turns, past {SPEED_SHARE:g} gain_c = '
            f'{SPEED_SHARE * gain_c:.2f} m/s; allowed <= {math.floor(fastest * 100) / 100:.2f}')
    need, why = spacing
    gap, i, j, s = path.closest_slots(offsets) if len(b) > 1 else (math.inf, 0, 0, 0.0)
    if gap < need:
        raise ConfigError(
            f"parameter 'formation_path' is invalid: slots {i} and {j} come {gap:.3f} m apart "
            f'{s:.1f} m along it, closer than {need:g} m ({why}); allowed turns that keep them '
            'apart (wider turns, or a wider formation)')


def of_config(cfg, shape):
    """
    Return the configured FormationPath (starting at formation_start) and its offsets, or None.

    ``shape`` (N, >= 2): the formation's goals, whose positions are the offsets (a, b).
    Raises ConfigError for a path some slot cannot follow (check).
    """
    if not cfg.formation_path:
        return None
    path = FormationPath.of(cfg.formation_path, cfg.formation_speed, cfg.formation_start)
    offsets = np.asarray(shape, dtype=float)[:, :2]
    check(path, offsets, cfg.turning_radius, cfg.gain_c, formations.goal_spacing(cfg))
    return path, offsets
