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
The `pose` law's common barrier (M3, M15): its force on each robot, from neighbours and map.

beta_ij = h(s)/s^2 between robots, h the bump of (a, b, p) = (bump_a, bump_b, bump_p), and
the obstacle term of (a / 2, a, p); between point robots on the rear axles, between bodies
on their covers (M22).
"""
from ...core.potentials import (body_collision_force, body_obstacle_force, collision_force,
                                obstacle_force)


class Barrier:
    """The barrier of ``bump`` and ``obstacle_bump`` (a, b, p), robots of ``body``."""

    def __init__(self, bump, obstacle_bump, body, wheelbase, obstacles=None):
        self.bump, self.obstacle_bump = bump, obstacle_bump
        self.body, self.wheelbase = body, wheelbase
        self.obstacles = obstacles          # an OccupancyMap, or None

    def force(self, q, nbrs):
        """Return the barrier's gradient in position at the states ``q`` (N, >= 3), (N, 2)."""
        if self.body.is_point:
            return (collision_force(q[:, :2], nbrs, self.bump, s_goal=float('inf'))
                    + obstacle_force(q[:, :2], self.obstacles, self.obstacle_bump))
        return (body_collision_force(q, nbrs, self.bump, self.body, self.wheelbase)
                + body_obstacle_force(q, self.obstacles, self.obstacle_bump, self.body,
                                      self.wheelbase))
