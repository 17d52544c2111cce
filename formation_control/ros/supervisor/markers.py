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
RViz markers: a car arrow and a body per robot, the goals, sensing-range edges, obstacles.

A moving formation adds its centre's path (ns 'path') and the slots where they are now
(ns 'slots').
"""
import math

from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

FRAME = 'map'
OBSTACLES_EVERY = 5        # the obstacles go with every fifth array: RViz keeps them
ROBOT = ColorRGBA(r=0.1, g=0.4, b=0.9, a=1.0)
GOAL = ColorRGBA(r=0.1, g=0.7, b=0.2, a=0.6)
EDGE = ColorRGBA(r=0.9, g=0.5, b=0.1, a=0.8)
OBSTACLE = ColorRGBA(r=0.3, g=0.3, b=0.3, a=1.0)
SLOT = ColorRGBA(r=0.6, g=0.2, b=0.7, a=0.8)


def _pose(x, y, theta):
    return Pose(position=Point(x=float(x), y=float(y)),
                orientation=Quaternion(z=math.sin(theta / 2), w=math.cos(theta / 2)))


def _arrow(header, ns, i, pose, colour):
    return Marker(header=header, ns=ns, id=i, type=Marker.ARROW, action=Marker.ADD,
                  pose=_pose(*pose), scale=Vector3(x=0.8, y=0.15, z=0.15), color=colour)


def _outline(header, i, corners, colour):
    """Return a LINE_STRIP round one body's closed outline (M + 1, 2) (ns 'bodies')."""
    return Marker(header=header, ns='bodies', id=i, type=Marker.LINE_STRIP, action=Marker.ADD,
                  pose=_pose(0, 0, 0), scale=Vector3(x=0.02), color=colour,
                  points=[Point(x=float(x), y=float(y)) for x, y in corners])


def team_markers(poses, goals, sensing_radius, stamp, body=None):
    """
    Return the team's markers: robots and goals as arrows, the sensing graph, the bodies.

    ``poses``: a list of (x, y, theta) or None per robot; ``goals`` (N, 3); ``body`` a
    footprint.Body: each robot's outline (ns 'bodies'), none for a point.
    """
    header = Header(frame_id=FRAME, stamp=stamp)
    out = MarkerArray()
    known = [(i, p) for i, p in enumerate(poses) if p is not None]
    out.markers += [_arrow(header, 'robots', i, p, ROBOT) for i, p in known]
    if body is not None and not body.is_point and known:
        shapes = body.closed_outlines(np.array([p for _, p in known], dtype=float))
        out.markers += [_outline(header, i, shape, ROBOT) for (i, _), shape in zip(known, shapes)]
    out.markers += [_arrow(header, 'goals', i, g, GOAL) for i, g in enumerate(goals)]
    edges = Marker(header=header, ns='sensing', id=0, type=Marker.LINE_LIST, action=Marker.ADD,
                   pose=_pose(0, 0, 0), scale=Vector3(x=0.03), color=EDGE)
    for a, (i, p) in enumerate(known):
        for j, q in known[a + 1:]:
            if math.hypot(p[0] - q[0], p[1] - q[1]) <= sensing_radius:
                edges.points += [Point(x=float(p[0]), y=float(p[1])),
                                 Point(x=float(q[0]), y=float(q[1]))]
    out.markers.append(edges)
    return out


def path_markers(centre, slots, stamp):
    """Return a moving formation's markers: a LINE_STRIP of ``centre`` (M, 2), slot arrows."""
    header = Header(frame_id=FRAME, stamp=stamp)
    line = Marker(header=header, ns='path', id=0, type=Marker.LINE_STRIP, action=Marker.ADD,
                  pose=_pose(0, 0, 0), scale=Vector3(x=0.05), color=SLOT,
                  points=[Point(x=float(x), y=float(y)) for x, y in centre])
    return [line] + [_arrow(header, 'slots', i, slot, SLOT) for i, slot in enumerate(slots)]


def obstacle_marker(occupancy_map, stamp):
    """Return a CUBE_LIST of the map's obstacle cells (ns 'obstacles'), one cube per cell."""
    rows, cols = np.nonzero(occupancy_map.obstacle[::-1])       # rows from the bottom
    r = occupancy_map.resolution
    x0, y0 = occupancy_map.origin
    marker = Marker(header=Header(frame_id=FRAME, stamp=stamp), ns='obstacles', id=0,
                    type=Marker.CUBE_LIST, action=Marker.ADD, pose=_pose(0, 0, 0),
                    scale=Vector3(x=r, y=r, z=0.3), color=OBSTACLE)
    marker.points = [Point(x=float(x0 + (c + 0.5) * r), y=float(y0 + (w + 0.5) * r), z=0.15)
                     for w, c in zip(rows, cols)]
    return marker


class MarkerFeed:
    """
    The team's markers on ``publisher``, with the map's ``obstacles`` (or None) now and then.

    ``sensing_radius`` R draws the sensing graph; ``body`` a footprint.Body.
    """

    def __init__(self, publisher, obstacles, sensing_radius, body):
        self.publisher, self.obstacles = publisher, obstacles
        self.sensing_radius, self.body = sensing_radius, body
        self.sent = 0

    def publish(self, poses, goals, stamp, moving=None):
        """
        Publish and return the markers of ``poses`` (team_markers) and ``goals``.

        ``moving``: a moving formation's (centre (M, 2), slots (N, 3)) now, or None.
        """
        msg = team_markers(poses, goals, self.sensing_radius, stamp, self.body)
        if moving is not None:
            msg.markers += path_markers(*moving, stamp)
        self.sent += 1
        if self.obstacles is not None and self.sent % OBSTACLES_EVERY == 1:
            msg.markers.append(obstacle_marker(self.obstacles, stamp))
        self.publisher.publish(msg)
        return msg
