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
from .proximity import nearest_other, pairs_within, team_nearest_other
from .reeds_shepp import shortest_length

POSITION_TOL = 0.01        # m
HEADING_TOL_DEG = 1.0      # degrees
COLLISION_DISTANCE = 0.1   # m
CAPTURE_DISTANCE = 0.5     # m: a moving formation is captured once every slot error stays below
TRACKING_DISTANCE = 0.05   # m: ... and tracks once every slot error stays below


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


class Closest:
    """
    How close B teams' robots came to something (an obstacle, an intruder), and who touched.

    ``least`` (B,) [m], inf before the first sample; ``contacts`` one set per team of the
    robots that came within ``distance`` of it.
    """

    def __init__(self, teams, distance):
        self.least, self.distance = np.full(teams, math.inf), distance
        self.contacts = [set() for _ in range(teams)]

    def take(self, d):
        """Take each robot's distance ``d`` (B, team) [m] at one sample."""
        nearest = d.min(axis=1)
        self.least = np.minimum(self.least, nearest)
        for b in np.flatnonzero(nearest < self.distance):
            self.contacts[b].update(np.flatnonzero(d[b] < self.distance).tolist())

    def seen(self, b):
        """Return team b's least distance, None before the first sample."""
        return None if math.isinf(self.least[b]) else float(self.least[b])


class Odometer:
    """Each robot's distance driven since a formation's goals came (a chord per sample)."""

    def __init__(self):
        self.start = self.last = self.driven = None

    def take(self, poses):
        """Add each robot's distance since the last sample, ``poses`` (N, >= 2)."""
        if self.start is None:
            self.start, self.driven = np.array(poses[:, :3], dtype=float), np.zeros(len(poses))
        else:
            self.driven += np.hypot(*(poses[:, :2] - self.last[:, :2]).T)
        self.last = np.array(poses[:, :3], dtype=float)


class Metrics:
    """
    Convergence, separation, collisions and input bounds over a run.

    Separations are the gaps between the robots' bodies (``body``, a footprint.Body; None:
    points, the axles' distances, M19); a collision is a pair closer than
    ``collision_distance``. With ``obstacles`` (an OccupancyMap) also the least clearance
    of the axles to them, and the robots that came within ``collision_distance`` of one
    (contacts). With ``car`` (turning radius r [m],
    top speed c [m/s]) also how near the shortest each robot drove (path_efficiency, M17).
    ``team_size`` (default all robots): the robots are independent teams of this many consecutive
    rows (a batch of seeded runs), each measured on its own: the measures are one per team,
    arrays (B,) and lists of B sets of robot indices within the team; summary(b) is team b's.
    """

    def __init__(self, goals, obstacles=None, car=None, team_size=None, body=None,
                 collision_distance=COLLISION_DISTANCE):
        self.goals = np.asarray(goals, dtype=float)
        self.body = None if body is None or body.is_point else body
        self.collision_distance = collision_distance
        self.team_size = len(self.goals) if team_size is None else team_size
        teams = len(self.goals) // self.team_size
        self.obstacles, self.car, self.odometer = obstacles, car, Odometer()
        self.obstacle = Closest(teams, collision_distance)     # the axles' clearance
        self.intruder = Closest(teams, collision_distance)
        self.since = np.full(teams, np.nan)     # start of the all-converged stretch, or NaN
        self.min_separation = np.full(teams, math.inf)
        self.collision_pairs = [set() for _ in range(teams)]
        self.max_abs = {key: np.zeros(teams) for key in ('v', 'omega', 'phi')}
        self.final = None

    def _per_team(self, values):
        """Return robot ``values`` (N, ...) as (B, team, ...)."""
        return values.reshape((len(self.since), -1) + values.shape[1:])

    def update(self, t, poses, phi, u, intruders=()):
        """One sample: the poses at t, the steering and inputs applied, intruders (K, 3)."""
        self.observe(t, poses)
        self.bound(phi, u)
        if len(intruders):
            self.observe_intruders(poses, intruders)

    def observe_intruders(self, poses, intruders):
        """Take the robots' distances to the intruders (K, >=2); contacts: closer than 0.1 m."""
        d = np.hypot(*(poses[:, None, :2] - np.asarray(intruders)[None, :, :2]).transpose(2, 0, 1))
        self.intruder.take(self._per_team(d.min(axis=1)))

    def observe(self, t, poses):
        self.odometer.take(poses)
        pos, head = goal_errors(poses, self.goals)
        self.final = (pos, head)
        inside = self._per_team(within_tolerance(pos, head)).all(axis=1)
        self.since = np.where(inside, np.where(np.isnan(self.since), t, self.since), np.nan)
        if self.body is None:
            self._observe_points(self._per_team(poses[:, :2]))
        else:
            self._observe_bodies(self._per_team(poses[:, :3]))
        if self.obstacles is not None:
            self.obstacle.take(self._per_team(self.obstacles.clearance(poses[:, :2])))

    def _observe_points(self, xy):
        """Separations and collisions of point robots, ``xy`` (B, team, 2)."""
        self.min_separation = np.minimum(self.min_separation,
                                         team_nearest_other(xy).min(axis=1))
        for b in np.flatnonzero(self.min_separation < self.collision_distance):
            self.collision_pairs[b].update(
                map(tuple, pairs_within(xy[b], self.collision_distance).tolist()))

    def _observe_bodies(self, q):
        """
        Separations and collisions of bodies at ``q`` (B, team, 3): the gaps (M19).

        Only pairs whose axles are within d_min + 4 rho + collision_distance can hold the
        least gap or a collision (d_min the closest axles, rho the body's reach).
        """
        reach = self.body.reach
        for b, team in enumerate(q):
            near = nearest_other(team[:, :2])[0].min()
            pairs = pairs_within(team[:, :2], near + 4.0 * reach + self.collision_distance)
            gaps = self.body.gaps(team[pairs[:, 0]], team[pairs[:, 1]])
            self.min_separation[b] = min(self.min_separation[b], float(gaps.min()))
            hit = pairs[gaps < self.collision_distance]
            self.collision_pairs[b].update(map(tuple, hit.tolist()))

    def settled(self, t, wait):
        """Whether every team has held its goals (within tolerance) for ``wait`` [s] by t."""
        return bool(np.all(t - self.since >= wait))

    def bound(self, phi, u):
        """Take the largest |V|, |omega| and |phi| of each team (or of a few of its robots)."""
        for key, arr in (('v', u[..., 0]), ('omega', u[..., 1]), ('phi', phi)):
            largest = np.abs(np.asarray(arr, dtype=float)).reshape(len(self.since), -1)
            self.max_abs[key] = np.maximum(self.max_abs[key], largest.max(axis=1))

    def set_goals(self, goals):
        """Measure convergence and path efficiency afresh against a new formation."""
        self.goals = np.asarray(goals, dtype=float)
        self.since = np.full_like(self.since, np.nan)
        self.odometer = Odometer()

    def path_efficiency(self, b=0):
        """
        Team b's distances driven over their shortest car paths, start to goal (M17).

        The Reeds-Shepp length at the car's turning radius; with it the lower bound on t_conv,
        the longest of those lengths at the top speed. None without ``car`` or a sample.
        """
        odometer = self.odometer
        if self.car is None or odometer.start is None:
            return None, None
        radius, speed = self.car
        start, goals, driven = (self._per_team(a)[b]
                                for a in (odometer.start, self.goals, odometer.driven))
        shortest = shortest_length(start, goals, radius)
        ratio = driven / np.maximum(shortest, 1e-9)
        # a robot that starts on its goal has no shortest path to compare with
        ratio = ratio[shortest > 0.01]
        return ratio, float(shortest.max()) / speed

    def summary(self, b=0):
        """
        Return team b's measures; before the first sample they are None.

        converged: every robot within tolerance at the last sample and since t_conv.
        """
        seen = self.final is not None
        ratio, lower_bound = self.path_efficiency(b)
        pos, head = ((self._per_team(e)[b] for e in self.final) if seen else (None, None))
        since = self.since[b]
        return {
            'converged': not np.isnan(since),
            't_conv': None if np.isnan(since) else float(since),
            'min_separation': float(self.min_separation[b]) if seen else None,
            'collisions': len(self.collision_pairs[b]),
            'max_position_error': float(pos.max()) if seen else None,
            'max_heading_error_deg': float(head.max()) if seen else None,
            'max_abs_v': float(self.max_abs['v'][b]),
            'max_abs_omega': float(self.max_abs['omega'][b]),
            'max_abs_phi': float(self.max_abs['phi'][b]),
            'min_obstacle_clearance': self.obstacle.seen(b),
            'obstacle_contacts': len(self.obstacle.contacts[b]),
            'min_intruder_distance': self.intruder.seen(b),
            'intruder_contacts': len(self.intruder.contacts[b]),
            'path_efficiency': (None if ratio is None or not len(ratio) else
                                {'mean': float(ratio.mean()), 'max': float(ratio.max())}),
            't_conv_lower_bound': lower_bound,
        }


class SlotErrors:
    """
    A moving formation's errors while its centre moves (S6): slot errors and shape errors.

    Per sample and robot the distance to its slot; per sample and team the shape error, the
    largest |s_ij - s^r_ij| over its pairs (s the robots' distances, s^r the slots'). The
    capture time: from the first sample after which every slot error of the team stays below
    CAPTURE_DISTANCE. Teams of ``team_size`` consecutive rows, as Metrics.
    """

    def __init__(self, team_size):
        self.team_size, self.t, self.slot, self.shape = team_size, [], [], []

    def observe(self, t, poses, slots):
        """Take the poses (N, >= 2) and the slots (N, >= 2) at time t."""
        xy, ref = (np.asarray(a, dtype=float)[:, :2].reshape(-1, self.team_size, 2)
                   for a in (poses, slots))
        self.t.append(t)
        self.slot.append(np.hypot(*(xy - ref).transpose(2, 0, 1)).astype(np.float32))
        self.shape.append(np.abs(_distances(xy) - _distances(ref)).max(axis=(1, 2)))

    def errors(self, b=0):
        """Return team b's sample times [s], (T,), and the slot errors measured [m], (T, n)."""
        return (np.array(self.t), np.array([e[b] for e in self.slot])
                .reshape(len(self.t), self.team_size))

    def summary(self, b=0):
        """
        Return team b's formation_error: the capture time and the errors after it [m].

        Also ``tracking``: from the first sample after which every slot error stays below
        TRACKING_DISTANCE, its time and the slot errors after it (the capture's transient
        left out). None before the first sample; after a run the team never stayed captured
        in, the capture time and the statistics are None (and tracking, where it never
        tracked).
        """
        if not self.t:
            return None
        slot = self.errors(b)[1]
        first = _stays_below(slot, CAPTURE_DISTANCE)
        if first is None:
            return {'capture_time': None, 'capture_distance': CAPTURE_DISTANCE}
        shape = np.array([e[b] for e in self.shape[first:]])
        tracking = _stays_below(slot, TRACKING_DISTANCE)
        return {'capture_time': float(self.t[first]), 'capture_distance': CAPTURE_DISTANCE,
                'slot': _stats(slot[first:].ravel()), 'shape': _stats(shape),
                'tracking': None if tracking is None else {
                    'time': float(self.t[tracking]), 'distance': TRACKING_DISTANCE,
                    'slot': _stats(slot[tracking:].ravel())}}


def _stays_below(errors, bound):
    """Return the first row of ``errors`` (T, N) from which every one stays below ``bound``."""
    outside = np.flatnonzero(errors.max(axis=1) >= bound)
    first = 0 if not len(outside) else int(outside[-1]) + 1
    return None if first == len(errors) else first


def _distances(xy):
    """Return the teams' pairwise distances (B, n, n) of points ``xy`` (B, n, 2)."""
    return np.hypot(*(xy[:, :, None] - xy[:, None]).transpose(3, 0, 1, 2))


def _stats(values):
    return {'median': float(np.median(values)), 'p95': float(np.percentile(values, 95.0)),
            'max': float(values.max())}
