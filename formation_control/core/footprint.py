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
A robot's body as nav2 gives it: a ``footprint`` polygon in base_link, or a ``robot_radius``.

base_link is the car's reference point, the rear axle's centre (eq. 23), x forward, y left.
A footprint is nav2's string, ``"[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05,
0.15]]"``: a simple polygon (its vertices in order, either way round, at least three); a
robot_radius r a disc about base_link. Without either, the robot is a point (its axle):
distances between robots are then between axles.

The gap between two bodies is the least distance between them, 0 where they touch or
overlap (docs/math.md, "Bodies"). Arrays: ``poses`` (P, 3) x, y, theta; a polygon (M, 2).
"""
import re

import numpy as np

from .params import ConfigError

NUMBER = r'\s*(-?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*'
POINT = re.compile(rf'\[{NUMBER},{NUMBER}\]')


def parse(text, name='footprint'):
    """
    Return the polygon (M, 2) of nav2's footprint string ``text``; '' or '[]': None.

    A malformed string, fewer than three points, a repeated point or crossing edges are a
    ConfigError naming ``name`` and the allowed form.
    """
    body = text.strip()
    if body in ('', '[]'):
        return None
    allowed = ('allowed nav2\'s form "[[x0, y0], [x1, y1], [x2, y2], ...]": three or more '
               'points [m] of a simple polygon in base_link')
    inner = body[1:-1] if body.startswith('[') and body.endswith(']') else None
    points = POINT.findall(inner) if inner is not None else []
    rebuilt = ','.join(f'[{x},{y}]' for x, y in points)
    if inner is None or re.sub(r'\s', '', inner) != re.sub(r'\s', '', rebuilt) or \
            len(points) < 3:
        raise ConfigError(f'parameter {name!r} = {text!r} is invalid: {allowed}')
    polygon = np.array(points, dtype=float)
    if not np.all(np.isfinite(polygon)) or _repeats(polygon) or _self_crossing(polygon):
        raise ConfigError(f'parameter {name!r} = {text!r} is invalid: {allowed} (no repeated '
                          'point, no crossing edges)')
    return polygon


def to_string(polygon):
    """Return nav2's footprint string of ``polygon`` (M, 2)."""
    return '[' + ', '.join(f'[{x:g}, {y:g}]' for x, y in polygon) + ']'


def _repeats(polygon):
    return len(np.unique(np.round(polygon, 12), axis=0)) < len(polygon)


def _self_crossing(polygon):
    """Whether two edges of ``polygon`` that share no vertex cross or touch."""
    m = len(polygon)
    a, b = polygon, np.roll(polygon, -1, axis=0)
    for i in range(m):
        for j in range(i + 2, m):
            if i == 0 and j == m - 1:
                continue                     # neighbours through the closing edge
            if _segments_meet(a[i], b[i], a[j], b[j]):
                return True
    return False


class Body:
    """
    The team's robot body: a polygon (M, 2) in base_link, a disc of ``radius``, or a point.

    ``reach``: the farthest any part of the body lies from base_link [m] (0 for a point).
    ``centre`` (2,) and ``radius_cover``: the disc that covers the body (M20), its centre
    in base_link the middle of the body's bounding box.
    """

    def __init__(self, polygon=None, radius=0.0):
        if polygon is not None and radius:
            raise ConfigError("parameters 'footprint' and 'robot_radius' are both set: "
                              'allowed one of them')
        self.polygon = None if polygon is None else np.asarray(polygon, dtype=float)
        self.radius = float(radius)
        self.reach = (float(np.hypot(*self.polygon.T).max()) if self.polygon is not None
                      else self.radius)
        if self.polygon is None:
            self.centre, self.radius_cover = np.zeros(2), self.radius
        else:
            self.centre = 0.5 * (self.polygon.min(axis=0) + self.polygon.max(axis=0))
            self.radius_cover = float(np.hypot(*(self.polygon - self.centre).T).max())

    @classmethod
    def of(cls, footprint='', robot_radius=0.0):
        """Return the Body of nav2's parameters ``footprint`` (string) and ``robot_radius``."""
        return cls(parse(footprint), robot_radius)

    @property
    def is_point(self):
        return self.polygon is None and self.radius == 0.0

    @property
    def cover_span(self):
        """Return 2 rho_c + 2 |c| [m]: the most the covers add to the axles' distance (M20)."""
        return 2.0 * self.radius_cover + 2.0 * float(np.hypot(*self.centre))

    def centres(self, poses):
        """Return the cover's centre in the world frame, (..., 2), at ``poses`` (..., 3)."""
        poses = np.asarray(poses, dtype=float)
        if not np.any(self.centre):          # about the axle: no rotation to compute
            return poses[..., :2].copy()
        c, s = np.cos(poses[..., 2]), np.sin(poses[..., 2])
        cx, cy = self.centre
        return np.stack([poses[..., 0] + c * cx - s * cy, poses[..., 1] + s * cx + c * cy],
                        axis=-1)

    def cover_gaps(self, poses, others):
        """
        Return the covers' gaps ||C_i - C_j|| - 2 rho_c (M20), (N, K).

        ``poses`` (N, 3) the robots', ``others`` (N, K, 3) each robot's neighbours'.
        """
        d = self.centres(poses)[:, None, :] - self.centres(others)
        return np.hypot(d[..., 0], d[..., 1]) - 2.0 * self.radius_cover

    def centre_motion(self, curvature):
        """
        Return (lambda, alpha) of (M21) for a car whose curvature |k| <= ``curvature``.

        The cover's centre moves at most lambda |V| and its direction of travel lies within
        alpha of the car's (pi where it may point anywhere).
        """
        cx, cy = np.abs(self.centre)
        lam = float(np.hypot(1.0 + curvature * cy, curvature * cx))
        alpha = (np.pi if curvature * cy >= 1.0 else
                 float(np.arctan2(curvature * cx, 1.0 - curvature * cy)))
        return lam, alpha

    def outline(self, poses):
        """Return the polygon's vertices in the world frame, (P, M, 2), at ``poses`` (P, 3)."""
        poses = np.asarray(poses, dtype=float)
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        x, y = self.polygon[:, 0][None, :], self.polygon[:, 1][None, :]
        return np.stack([poses[:, :1] + c * x - s * y, poses[:, 1:2] + s * x + c * y], axis=-1)

    def closed_outlines(self, poses):
        """
        Return closed outlines (P, M + 1, 2) of the body at ``poses`` (P, 3), for drawing.

        A polygon's vertices, first one repeated; a disc as a 32-gon.
        """
        if self.polygon is not None:
            corners = self.outline(poses)
        else:
            a = np.linspace(0.0, 2.0 * np.pi, 32, endpoint=False)
            corners = np.asarray(poses, dtype=float)[:, None, :2] + self.radius * np.stack(
                [np.cos(a), np.sin(a)], axis=-1)[None]
        return np.concatenate([corners, corners[:, :1]], axis=1)

    def gaps(self, poses_a, poses_b):
        """
        Return the gap [m] between the body at ``poses_a`` (P, 3) and at ``poses_b`` (P, 3).

        0 where the bodies touch or overlap; for a point body the axles' distance.
        """
        a, b = np.asarray(poses_a, dtype=float), np.asarray(poses_b, dtype=float)
        if self.polygon is None:
            axles = np.hypot(a[:, 0] - b[:, 0], a[:, 1] - b[:, 1])
            return np.maximum(axles - 2.0 * self.radius, 0.0)
        return polygon_gaps(self.outline(a), self.outline(b))


def polygon_gaps(pa, pb):
    """
    Return the least distance between polygons ``pa`` (P, M, 2) and ``pb`` (P, M, 2).

    0 where an edge of one meets an edge of the other, or one holds a vertex of the other.
    """
    a0, a1 = pa, np.roll(pa, -1, axis=1)
    b0, b1 = pb, np.roll(pb, -1, axis=1)
    # every edge of a against every edge of b: (P, M, M)
    e = [x[:, :, None, :] for x in (a0, a1)] + [x[:, None, :, :] for x in (b0, b1)]
    dist = np.minimum.reduce([_point_segment(e[0], e[2], e[3]), _point_segment(e[1], e[2], e[3]),
                              _point_segment(e[2], e[0], e[1]), _point_segment(e[3], e[0], e[1])])
    gap = dist.min(axis=(1, 2))
    crossing = _segments_meet(*e).any(axis=(1, 2))
    inside = _contains(pb, pa[:, 0]) | _contains(pa, pb[:, 0])
    return np.where(crossing | inside, 0.0, gap)


def _point_segment(p, s0, s1):
    """Return the distance from points ``p`` to segments ``s0``-``s1`` (broadcast, last axis 2)."""
    d = s1 - s0
    length2 = np.sum(d * d, axis=-1)
    t = np.clip(np.sum((p - s0) * d, axis=-1) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    closest = s0 + t[..., None] * d
    return np.hypot(*np.moveaxis(p - closest, -1, 0))


def _cross(o, a, b):
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - \
        (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def _segments_meet(p0, p1, q0, q1):
    """Whether segments p0-p1 and q0-q1 cross or touch (broadcast, last axis 2)."""
    d1, d2 = _cross(q0, q1, p0), _cross(q0, q1, p1)
    d3, d4 = _cross(p0, p1, q0), _cross(p0, p1, q1)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    touch = ((d1 == 0) & _within(q0, q1, p0)) | ((d2 == 0) & _within(q0, q1, p1)) | \
        ((d3 == 0) & _within(p0, p1, q0)) | ((d4 == 0) & _within(p0, p1, q1))
    return proper | touch


def _within(s0, s1, p):
    """Whether ``p``, on the line of s0-s1, lies within the segment's bounding box."""
    return ((np.minimum(s0[..., 0], s1[..., 0]) <= p[..., 0])
            & (p[..., 0] <= np.maximum(s0[..., 0], s1[..., 0]))
            & (np.minimum(s0[..., 1], s1[..., 1]) <= p[..., 1])
            & (p[..., 1] <= np.maximum(s0[..., 1], s1[..., 1])))


def _contains(polygons, points):
    """Whether ``polygons`` (P, M, 2) hold ``points`` (P, 2) (even-odd rule)."""
    v0, v1 = polygons, np.roll(polygons, -1, axis=1)
    x, y = points[:, None, 0], points[:, None, 1]
    straddle = (v0[..., 1] > y) != (v1[..., 1] > y)
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):   # non-straddling
        x_at = v0[..., 0] + (y - v0[..., 1]) * (v1[..., 0] - v0[..., 0]) / \
            (v1[..., 1] - v0[..., 1])
    return (np.count_nonzero(straddle & (x < x_at), axis=1) % 2) == 1
