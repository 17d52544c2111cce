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
The docking path of the `pose` law: the curve a robot follows onto its goal pose.

In the goal frame (x~ along the goal heading u_f, y~ to its left) the path ends at the
goal with the goal's heading. On the approach side (xi = sigma x~ < 0) it is an arc of
signed curvature k for an arc length L_arc, then the straight tangent line at the arc's
start; past the goal it is the goal's heading line. k = 0 is the goal's heading line
itself. A robot's k is chosen once per goal set: straight when that line keeps clear of
the other robots' goals, else the bent path that keeps the most clearance
(docs/controller.md, "The modes").
"""
import numpy as np

from ..core.chained_form import goal_frame
from ..core.potentials import wrap_angle
from ..core.proximity import nearest

ARC_LENGTH = 3.0                 # m, L_arc
CURVATURE = 0.3                  # 1/m, |k| of a bent path (at most half the steering limit's)
CLEARANCE = 2.0                  # m, wanted distance from another goal to the path
CHECKED_LENGTH = 5.0             # m of path, from the goal back, checked for clearance


def frame(q, goals, k, sigma):
    """
    Return the path coordinates of poses ``q`` (N, >=3).

    They are the arc length s (signed like x~, 0 at the goal), the lateral offset y (left of
    the path tangent), the heading error dth, and the path curvature at the projection.
    """
    xt, yt, dth_goal = goal_frame(q, goals)
    if not np.any(k):
        return xt, yt, dth_goal, np.zeros(len(q))
    bent = k != 0.0
    kk = np.where(bent, k, 1.0)
    sgn = np.sign(kk)
    ry = yt - 1.0 / kk
    s_arc = np.arctan2(sgn * xt, -sgn * ry) / kk
    y_arc = sgn * (1.0 / np.abs(kk) - np.hypot(xt, ry))
    # past the arc's start: the tangent line there
    s0 = -sigma * ARC_LENGTH
    h0 = kk * s0
    ch, sh = np.cos(h0), np.sin(h0)
    ex, ey = xt - sh / kk, yt - (1.0 - ch) / kk
    xi = sigma * s_arc
    on_arc = bent & (xi <= 0.0) & (xi >= -ARC_LENGTH)
    on_line = bent & (xi < -ARC_LENGTH)
    s = np.where(on_arc, s_arc, np.where(on_line, s0 + ch * ex + sh * ey, xt))
    y = np.where(on_arc, y_arc, np.where(on_line, ch * ey - sh * ex, yt))
    heading = np.where(on_arc, k * s_arc, np.where(on_line, h0, 0.0))
    return s, y, wrap_angle(q[:, 2] - goals[:, 2] - heading), np.where(on_arc, k, 0.0)


def point(goals, k, sigma, s):
    """Return the path pose (x, y, theta) at arc length ``s`` (signed like x~, sigma s <= 0)."""
    kk = np.where(k != 0.0, k, 1.0)
    s_arc = np.clip(sigma * s, -ARC_LENGTH, 0.0) * sigma
    arc_x = np.where(k != 0.0, np.sin(kk * s_arc) / kk, s_arc)
    arc_y = np.where(k != 0.0, (1.0 - np.cos(kk * s_arc)) / kk, 0.0)
    h = k * s_arc
    rest = s - s_arc
    xt, yt = arc_x + rest * np.cos(h), arc_y + rest * np.sin(h)
    c, sn = np.cos(goals[:, 2]), np.sin(goals[:, 2])
    return np.column_stack([goals[:, 0] + c * xt - sn * yt, goals[:, 1] + sn * xt + c * yt,
                            wrap_angle(goals[:, 2] + h)])


def segments(goal, k, sigma, back):
    """
    Return one robot's docking path from ``back`` [m] before ``goal`` (3,) to it, as segments.

    Rows (x0, y0, th0, k, u): the start pose, the curvature and the signed extent along the
    car's heading (sigma times the length): the tangent line, then the arc of curvature k
    (ARC_LENGTH long, or what of it lies within ``back``); empty pieces left out.
    """
    arc = min(ARC_LENGTH, back) if k != 0.0 else 0.0
    start = point(goal[None, :], np.array([k]), np.array([sigma]), np.array([-sigma * back]))[0]
    line = [*start, 0.0, sigma * (back - arc)]
    arc_start = point(goal[None, :], np.array([k]), np.array([sigma]), np.array([-sigma * arc]))
    rows = [line, [*arc_start[0], k, sigma * arc]]
    return np.array([r for r in rows if r[4] != 0.0])


def choose_curvature(goals, sigma, known=None, max_curvature=CURVATURE, obstacles=None,
                     length=0.0, wanted=1.0):
    """
    Choose each robot's path curvature k.

    k is 0 if its path keeps CLEARANCE from every other known goal, else whichever of 0,
    +k_b, -k_b keeps the most, k_b = min(CURVATURE, max_curvature). ``known`` (M, 2) are the
    goal positions (default: the rows of ``goals``); a robot's own goal is not an obstacle.
    With ``obstacles`` (an OccupancyMap) a path must also keep ``wanted`` [m] from the map's
    obstacles from the goal to ``length`` (the staging distance) back (obstacle_clearance):
    each clearance counts as a share of the one wanted, the smaller share deciding.
    """
    known = goals[:, :2] if known is None else np.asarray(known, dtype=float).reshape(-1, 2)
    n = len(goals)
    ks = np.array([0.0, min(CURVATURE, max_curvature)])
    ks = np.append(ks, -ks[1])
    some = len(known) > 0
    samples = np.linspace(0.0, CHECKED_LENGTH, 21)
    share = np.full((n, len(ks)), np.inf)
    for c, kc in enumerate(ks):
        if some:
            pts = np.stack([point(goals, np.full(n, kc), sigma, -sigma * d)[:, :2]
                            for d in samples], axis=1)            # (N, samples, 2)
            share[:, c] = _clearance(known, pts, goals[:, :2]) / CLEARANCE
        if obstacles is not None:
            share[:, c] = np.minimum(share[:, c], obstacle_clearance(
                goals, np.full(n, kc), sigma, obstacles, length) / wanted)
    best = np.argmax(share, axis=1)
    return np.where(share[:, 0] >= 1.0, 0.0, ks[best])


def obstacle_clearance(goals, k, sigma, obstacles, length):
    """
    Return each path's smallest distance to the map's obstacles, goal to ``length`` back.

    ``length`` [m], a number or one per robot (N,); sampled every 10 cm or finer.
    """
    length = np.broadcast_to(np.asarray(length, dtype=float), (len(goals),))
    fractions = np.linspace(0.0, 1.0, int(np.ceil(length.max(initial=0.0) / 0.1)) + 1)
    pts = np.stack([point(goals, k, sigma, -sigma * f * length)[:, :2] for f in fractions],
                   axis=1)
    return obstacles.clearance(pts.reshape(-1, 2)).reshape(len(goals), -1).min(axis=1)


def _clearance(known, pts, own):
    """Smallest distance from each robot's path samples to a known goal that is not its own."""
    n, m, _ = pts.shape
    k = min(2, len(known))
    dist, idx = nearest(pts.reshape(-1, 2), known, k)
    dist, idx = dist.reshape(n, m, k), idx.reshape(n, m, k)
    own_hit = np.all(np.isclose(known[idx], own[:, None, None, :], atol=1e-9), axis=-1)
    dist = np.where(own_hit, np.inf, dist)
    return dist.min(axis=(1, 2))
