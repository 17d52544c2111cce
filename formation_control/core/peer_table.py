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
What one process's agents have heard of the team.

Each robot's newest good pose, when it was heard, and its goal. One table per process, fed
once per message and read by every agent of the process, so K agents in one process cost
N subscriptions, not K (N - 1) (math S7).

Pure numpy: the ROS side (subscriptions, checks, logging) is table_feed.TableFeed.
"""
import collections
import random

import numpy as np

from .neighbours import from_pairs

NEVER = np.iinfo(np.int64).min


class PeerTable:
    """
    Poses (N, 3) with the time each was heard, and goals (N, 3), NaN until heard.

    Times are ns of the reading node's clock. ``drop_fraction`` and ``delay`` are fault
    injection: the share of pose messages lost and the time each is held back before it counts
    as heard. ``car`` = (kappa, rate): the largest curvature [1/m] and the most a speed
    changes per second [m/s^2] (acceleration limits, M1c), for an upper bound on each robot's
    speed (``speed_bound``); None: speeds unknown (inf).
    """

    def __init__(self, num_robots, timeout, drop_fraction=0.0, delay=0.0, seed=0,
                 first_intruder=None, car=None):
        self.poses = np.zeros((num_robots, 3))
        self.heard_at = np.full(num_robots, NEVER, dtype=np.int64)
        self.goals = np.full((num_robots, 3), np.nan)
        self.timeout_ns = int(timeout * 1e9)
        self.drop_fraction = drop_fraction
        self.delay_ns = int(delay * 1e9)
        self.rng = random.Random(seed)
        self.delayed = collections.deque()   # (release time [ns], j, pose)
        self.goal_listeners = []             # f(j), called when robot j's goal changes
        self.first_intruder = num_robots if first_intruder is None else first_intruder
        self.car = car
        self.speed = np.full(num_robots, np.inf)    # a bound on |v| as of heard_at [m/s]

    def hear_pose(self, j, pose, now_ns):
        """Take a pose message of robot j that arrived at ``now_ns``."""
        if self.drop_fraction and self.rng.random() < self.drop_fraction:
            return
        if self.delay_ns:
            self.delayed.append((now_ns + self.delay_ns, j, pose))
        else:
            self.put(j, pose, now_ns)

    def put(self, j, pose, now_ns, speed=None):
        """
        Robot j's pose as of ``now_ns``, without transport (a robot of this process).

        ``speed``: its speed, where known (odometry); else bounded from the last two poses.
        """
        if self.car is not None:
            self.speed[j] = (abs(speed) if speed is not None else
                             self._speed_from(j, np.asarray(pose, dtype=float), now_ns))
        self.poses[j] = pose
        self.heard_at[j] = now_ns

    def _speed_from(self, j, pose, now_ns):
        """
        Return a bound on |v_j| at ``now_ns`` from its pose then and the one before (M13b).

        Over dt the car drove an arc of length L <= (2 / kappa) asin(kappa chord / 2); its
        mean speed L / dt is at most rate dt / 2 below the speed at the end.
        """
        if self.heard_at[j] == NEVER:
            return np.inf
        dt = (now_ns - self.heard_at[j]) * 1e-9
        if dt <= 0.0:
            return np.inf
        kappa, rate = self.car
        chord = float(np.hypot(*(pose[:2] - self.poses[j, :2])))
        arc = 2.0 / kappa * np.arcsin(min(1.0, 0.5 * kappa * chord)) if chord > 0.0 else 0.0
        return arc / dt + 0.5 * rate * dt

    def speed_bound(self, j, now_ns):
        """Return bounds on |v| (like ``j``) at ``now_ns``: as heard, plus rate times the age."""
        if self.car is None:
            return np.full(np.shape(j), np.inf)
        age = np.maximum(0, now_ns - self.heard_at[j]) * 1e-9
        return self.speed[j] + self.car[1] * age

    def hear_goal(self, j, goal):
        """Robot j's goal (x, y, theta); the listeners hear of a change."""
        goal = np.asarray(goal, dtype=float)
        if np.array_equal(self.goals[j], goal):
            return
        self.goals[j] = goal
        for listener in self.goal_listeners:
            listener(j)

    def heard(self, now_ns):
        """(N,) bool: the robots heard within the timeout."""
        while self.delayed and self.delayed[0][0] <= now_ns:
            _, j, pose = self.delayed.popleft()
            self.put(j, pose, now_ns)
        return self.heard_at >= now_ns - self.timeout_ns

    def neighbours(self, ids, own_xy, now_ns, radius, reach=0.0):
        """
        Return what robots ``ids`` (K,) at ``own_xy`` (K, 2) sense.

        Neighbours (K robots) of the others heard within ``radius`` (plus ``reach`` [m/s]
        times the pose's age: a silent robot may have driven closer), each pose's age the
        time since it was heard, and (K,) how many others of the team (intruders not
        counted) each has heard at all.
        """
        ids = np.asarray(ids)
        heard = self.heard(now_ns)
        cand = np.flatnonzero(heard)
        gap = self.poses[cand, :2] - np.asarray(own_xy, dtype=float)[:, None, :]
        ages = np.maximum(0, now_ns - self.heard_at[cand]) * 1e-9
        near = (np.hypot(gap[..., 0], gap[..., 1]) <= radius + reach * ages) & \
            (cand != ids[:, None])
        i, c = np.nonzero(near)
        j = cand[c]
        d = self.goals[ids[i], :2] - self.goals[j, :2]       # s_f (math S2), inf if unknown
        s_goal = np.nan_to_num(0.5 * np.sum(d * d, axis=1), nan=np.inf)
        age = np.maximum(0, now_ns - self.heard_at[j]) * 1e-9
        return (from_pairs(len(ids), i, j, self.poses[j], s_goal, age,
                           self.speed_bound(j, now_ns)),
                int(heard[:self.first_intruder].sum()) - heard[ids])

    def known_goals(self):
        """(M, 2): every goal position heard (the laws skip a robot's own)."""
        known = ~np.isnan(self.goals[:, 0])
        return self.goals[known, :2]
