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

"""The run's measures (math S6), accumulated sample by sample in bounded memory."""
import math

import numpy as np

from .potentials import wrap_angle
from .proximity import nearest_other, pairs_within
from .reeds_shepp import shortest_length

POSITION_TOL = 0.01        # m
HEADING_TOL_DEG = 1.0      # degrees
COLLISION_DISTANCE = 0.1   # m


def goal_errors(poses, goals):
    """Distance [m] and absolute heading error [deg] of each robot to its goal."""
    pos = np.hypot(poses[:, 0] - goals[:, 0], poses[:, 1] - goals[:, 1])
    head = np.degrees(np.abs(wrap_angle(poses[:, 2] - goals[:, 2])))
    return pos, head


def within_tolerance(pos_err, head_err_deg):
    """Which robots are at their goals: within POSITION_TOL and HEADING_TOL_DEG."""
    return (pos_err <= POSITION_TOL) & (head_err_deg <= HEADING_TOL_DEG)


def closest_pair(xy):
    """Return (i, j, distance) of the two closest of the points ``xy`` (N >= 2, 2)."""
    d, k = nearest_other(xy)
    i = int(np.argmin(d))
    return min(i, int(k[i])), max(i, int(k[i])), float(d[i])


def nearest_distances(xy):
    """Each robot's distance to its nearest other robot."""
    return nearest_other(xy)[0]


class Metrics:
    """
    Convergence, separation, collisions and input bounds over a run.

    With ``obstacles`` (an OccupancyMap) also the least clearance to them, and the robots
    that came within COLLISION_DISTANCE of one (contacts). With ``car`` (turning radius r [m],
    top speed c [m/s]) also how near the shortest each robot drove (path_efficiency, M17).
    """

    def __init__(self, goals, obstacles=None, car=None):
        self.goals = np.asarray(goals, dtype=float)
        self.obstacles = obstacles
        self.car = car
        self.start = self.last = self.driven = None      # the odometer, from the goals' set
        self.min_obstacle_clearance = math.inf
        self.obstacle_contacts = set()
        self.min_intruder_distance = None      # None: no intruder seen
        self.intruder_contacts = set()
        self.since = None           # first sample of the current all-converged stretch
        self.min_separation = math.inf
        self.collision_pairs = set()
        self.max_abs = {'v': 0.0, 'omega': 0.0, 'phi': 0.0}
        self.final = None

    def update(self, t, poses, phi, u, intruders=()):
        """One sample: the poses at t, the steering and inputs applied, intruders (K, 3)."""
        self.observe(t, poses)
        self.bound(phi, u)
        if len(intruders):
            self.observe_intruders(poses, intruders)

    def observe_intruders(self, poses, intruders):
        """Take the robots' distances to the intruders (K, >=2); contacts: closer than 0.1 m."""
        d = np.hypot(*(poses[:, None, :2] - np.asarray(intruders)[None, :, :2]).transpose(2, 0, 1))
        nearest = float(d.min())
        self.min_intruder_distance = (nearest if self.min_intruder_distance is None
                                      else min(self.min_intruder_distance, nearest))
        self.intruder_contacts.update(np.flatnonzero(d.min(axis=1) < COLLISION_DISTANCE).tolist())

    def observe(self, t, poses):
        self._odometer(poses)
        pos, head = goal_errors(poses, self.goals)
        self.final = (pos, head)
        inside = np.all(within_tolerance(pos, head))
        self.since = (self.since if self.since is not None else t) if inside else None
        nearest = float(nearest_distances(poses[:, :2]).min())
        self.min_separation = min(self.min_separation, nearest)
        if self.min_separation < COLLISION_DISTANCE:
            self.collision_pairs.update(
                map(tuple, pairs_within(poses[:, :2], COLLISION_DISTANCE).tolist()))
        if self.obstacles is not None:
            clearance = self.obstacles.clearance(poses[:, :2])
            self.min_obstacle_clearance = min(self.min_obstacle_clearance,
                                              float(clearance.min()))
            self.obstacle_contacts.update(np.flatnonzero(clearance < COLLISION_DISTANCE).tolist())

    def bound(self, phi, u):
        for key, arr in (('v', u[..., 0]), ('omega', u[..., 1]), ('phi', phi)):
            self.max_abs[key] = max(self.max_abs[key], float(np.max(np.abs(arr))))

    def _odometer(self, poses):
        """Add each robot's distance since the last sample (a chord per sample interval)."""
        if self.start is None:
            self.start, self.driven = np.array(poses[:, :3], dtype=float), np.zeros(len(poses))
        else:
            self.driven += np.hypot(*(poses[:, :2] - self.last[:, :2]).T)
        self.last = np.array(poses[:, :3], dtype=float)

    def set_goals(self, goals):
        """Measure convergence and path efficiency afresh against a new formation."""
        self.goals = np.asarray(goals, dtype=float)
        self.since = None
        self.start = self.last = self.driven = None

    def path_efficiency(self):
        """
        Each robot's distance driven over its shortest car path, start to goal (M17).

        The Reeds-Shepp length at the car's turning radius; with it the lower bound on t_conv,
        the longest of those lengths at the top speed. None without ``car`` or a sample.
        """
        if self.car is None or self.start is None:
            return None, None
        radius, speed = self.car
        shortest = shortest_length(self.start, self.goals, radius)
        ratio = self.driven / np.maximum(shortest, 1e-9)
        # a robot that starts on its goal has no shortest path to compare with
        ratio = ratio[shortest > 0.01]
        return ratio, float(shortest.max()) / speed

    def summary(self):
        """
        converged: every robot within tolerance at the last sample and since t_conv.

        Before the first sample the measures are None.
        """
        seen = self.final is not None
        ratio, lower_bound = self.path_efficiency()
        return {
            'converged': self.since is not None,
            't_conv': self.since,
            'min_separation': self.min_separation if seen else None,
            'collisions': len(self.collision_pairs),
            'max_position_error': float(self.final[0].max()) if seen else None,
            'max_heading_error_deg': float(self.final[1].max()) if seen else None,
            'max_abs_v': self.max_abs['v'],
            'max_abs_omega': self.max_abs['omega'],
            'max_abs_phi': self.max_abs['phi'],
            'min_obstacle_clearance': (None if self.obstacles is None or not seen
                                       else self.min_obstacle_clearance),
            'obstacle_contacts': len(self.obstacle_contacts),
            'min_intruder_distance': self.min_intruder_distance,
            'intruder_contacts': len(self.intruder_contacts),
            'path_efficiency': (None if ratio is None or not len(ratio) else
                                {'mean': float(ratio.mean()), 'max': float(ratio.max())}),
            't_conv_lower_bound': lower_bound,
        }
