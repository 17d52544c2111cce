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
STAGE round a map's obstacles (M16, math S4.5): each robot's route and its running target.

A STAGE robot with a route targets the route's point ``lookahead`` further along than its
own projection on it (which only moves forwards), with the heading of the robot's bearing
to it (vth = 0 in M10: the polar law pursues the point), driven forwards or in reverse,
whichever its heading at the route's start is closer to. Within ``lookahead`` of the
route's end the route is done: the staging pose itself is the target.
"""
import numpy as np

from ...core import route
from ...core.potentials import wrap_angle
from ...core.route import Router


class RouteFollower:
    """
    The routes of n robots on the map ``obstacles`` (an OccupancyMap).

    ``clearances``: those a route tries, widest first; ``lookahead`` [m]. Per robot: its
    polyline (K_i, 2) or None (``routes``), all of them padded (N, K, 2), how far along it
    is, the direction it drives it in.
    """

    def __init__(self, obstacles, n, clearances, lookahead):
        self.obstacles, self.router = obstacles, Router(obstacles)
        self.clearances, self.lookahead = clearances, lookahead
        self.routes, self.route_array = [None] * n, None
        self.along, self.sigma = np.zeros(n), np.ones(n)

    def follow(self, q, fresh, staging, stage, approach, sigma):
        """
        Return STAGE's target poses (N, 3), drive directions (N,) and who follows a route.

        ``fresh`` (N,) bool: the robots to route anew, from their poses ``q`` to their
        ``approach`` points (N, 3); ``staging`` (N,) bool: the robots in STAGE; ``stage``
        (N, 3) their staging poses, the target where no route runs, in the docking
        direction ``sigma`` (N,).
        """
        self._plan(q, np.flatnonzero(fresh), approach)
        routed = staging & np.array([r is not None for r in self.routes])
        if np.any(routed):
            lines = self.route_array[routed]
            along = np.maximum(self.along[routed], route.project(lines, q[routed, :2]))
            self.along[routed] = along
            done = along + self.lookahead >= route.arc_lengths(lines)[:, -1]
            for i in np.flatnonzero(routed)[done]:
                self.routes[i] = None             # at the route's end: the staging pose
            routed[routed] = ~done
        target, sigma = stage.copy(), sigma.copy()
        if np.any(routed):
            xy = route.point_at(self.route_array[routed], self.along[routed] + self.lookahead)
            sigma[routed] = self.sigma[routed]
            # heading as seen from the robot (vth = 0): the polar law pursues the point
            bearing = np.arctan2(xy[:, 1] - q[routed, 1], xy[:, 0] - q[routed, 0])
            target[routed] = np.column_stack(
                [xy, wrap_angle(bearing + np.where(sigma[routed] > 0, 0.0, np.pi))])
        return target, sigma, routed

    def _plan(self, q, rows, approach):
        """Route robots ``rows`` anew; keep every route padded in route_array."""
        for i in rows:
            polyline = self.routes[i] = self._route(q[i, :2], approach[i, :2])
            self.along[i] = 0.0
            if polyline is not None:
                first = np.arctan2(*(polyline[1] - polyline[0])[::-1])
                self.sigma[i] = 1.0 if np.cos(first - q[i, 2]) >= 0.0 else -1.0
        lines = [np.zeros((2, 2)) if r is None else r for r in self.routes]
        longest = max(len(line) for line in lines)
        if self.route_array is None or self.route_array.shape[1] != longest:
            self.route_array = route.pad(lines)
        elif rows.size:                          # the same padded length: the new rows only
            self.route_array[rows] = route.pad([lines[i] for i in rows], longest)

    def _route(self, start, approach):
        """
        Return a polyline (K, 2) from ``start`` to ``approach`` round the obstacles, or None.

        None where the straight line keeps the widest clearance (the polar law drives as in
        open space), or where no route keeps even the least; else the route of the widest
        it keeps.
        """
        if route.segment_clear(self.obstacles, start, approach, self.clearances[0]):
            return None
        for clearance in self.clearances:
            waypoints = self.router.route(start, approach, clearance)
            if waypoints is not None:
                return np.vstack([start, waypoints])
        return None
