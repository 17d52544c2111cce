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
One sample's geometry for the `pose` law, from the poses, goals, neighbours and docking paths.

The docking path frame (s, y, th_m, k; M8), the errors to goal and staging pose, and what is
near: neighbours by the gap the barrier sees, and with a map the nearest obstacle point.
Computed once per sample and only read after.
"""
from dataclasses import dataclass

import numpy as np

from .. import docking_path
from ...core.potentials import wrap_angle


class SampleGeometry:
    """
    The geometry of n robots at one sample, (N,) arrays unless named otherwise.

    s, y, dth_path, k_path: the docking path frame; dth the heading error to the goal;
    e_goal, e_stage the distances to the goal and to the staging pose ``staging`` (N, 3);
    near, lower_near: a neighbour (lower-id) or obstacle within g.near; lower_in_range: a
    lower-id neighbour sensed; ``nbrs`` the neighbours, ``others`` they and each robot's
    nearest obstacle point (Points), for the right-hand rule and YIELD.
    """

    def __init__(self, q, goals, nbrs, docking, ids, gains, body):
        self.nbrs, obstacles = nbrs, docking.obstacles
        self.s, self.y, self.dth_path, self.k_path = docking_path.frame(
            q, goals, docking.k_dock, docking.sigma)
        self.dth = wrap_angle(q[:, 2] - goals[:, 2])
        self.e_goal = np.hypot(q[:, 0] - goals[:, 0], q[:, 1] - goals[:, 1])
        self.staging = docking.staging(goals)
        self.e_stage = np.hypot(*(self.staging[:, :2] - q[:, :2]).T)
        # "near" on the gap the barrier sees: the bodies' covers (M22)
        dist = np.where(nbrs.mask, body.cover_gaps(q[:, :3], nbrs.poses), np.inf)
        lower = nbrs.ids < ids[:, None]
        self.near = np.any(dist < gains.near, axis=1)
        self.lower_near = np.any((dist < gains.near) & lower, axis=1)
        self.lower_in_range = np.any(nbrs.mask & lower, axis=1)
        self.sensed = np.any(nbrs.mask, axis=1)
        self.others = nbrs
        if obstacles is not None:       # an obstacle close by counts as a neighbour: YIELD
            clearance = obstacles.clearance(q[:, :2])
            self.near = self.near | (clearance < gains.near)
            self.others = _with_obstacle_points(nbrs, obstacles, q, clearance,
                                                gains.right_hand_radii[1])


@dataclass
class Points:
    """Points the right-hand rule keeps on the left: pos (N, K, 2), mask (N, K)."""

    pos: np.ndarray
    mask: np.ndarray


def _with_obstacle_points(nbrs, obstacles, q, clearance, reach):
    """
    Return the neighbours and each robot's nearest obstacle point (``clearance`` (N,) its).

    The point counts where it is within ``reach`` (the right-hand rule's outer radius).
    """
    point = obstacles.nearest_point(q[:, :2], clearance)
    near = clearance < reach
    return Points(np.concatenate([nbrs.pos, point[:, None, :]], axis=1),
                  np.concatenate([nbrs.mask, near[:, None]], axis=1))
