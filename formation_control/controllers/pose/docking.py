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
Each robot's way onto its goal for the `pose` law: its docking path and staging pose.

Per robot (N,): sigma the drive direction along the docking path (+1 forwards), k_dock the
path's curvature (0: the goal's heading line, M8), staging_extra how far a push-back moved
the staging pose back. With a map the docking paths keep clear of the obstacles, and
``unreachable`` lists the goals no car can dock at.
"""
import numpy as np

from .. import docking_path
from ...core.chained_form import goal_frame


class Docking:
    """
    The docking paths of n robots (``ids``), in teams of ``team_size`` consecutive rows.

    ``gains`` the law's gains; ``max_curvature`` the car's; ``bump`` the barrier's radii (a, b):
    a goal closer than a to an obstacle is refused; ``reach`` the obstacle barrier's (M15).
    """

    def __init__(self, gains, n, ids, team_size, max_curvature, bump, reach):
        self.gains, self.ids, self.team_size = gains, ids, team_size
        self.k_max = 0.5 * max_curvature     # bent paths leave half the steering for tracking
        self.bump_a, self.reach = bump[0], reach
        # the clearances a route tries, widest first; the last is the least a path keeps
        self.clearances = (bump[1], bump[0], 0.5 * bump[0])
        self.obstacles, self.unreachable = None, {}
        self.sigma, self.k_dock = np.ones(n), np.zeros(n)
        self.staging_extra, self.push_backs = np.zeros(n), np.zeros(n, dtype=int)

    def reset(self, q, goals, known_goals, rows):
        """Take new goals for ``rows``: sigma forwards if behind the goal line, the paths."""
        along = goal_frame(q, goals)[0]
        self.sigma = np.where(rows, np.where(along < 0.0, 1.0, -1.0), self.sigma)
        self.replan(goals, known_goals)
        self.staging_extra = np.where(rows, 0.0, self.staging_extra)
        self.push_backs = np.where(rows, 0, self.push_backs)
        if self.obstacles is not None:
            self._check_goals(goals, rows)

    def replan(self, goals, known_goals=None):
        """Plan the docking paths, clear of the other ``known_goals`` and of the obstacles."""
        def choose(sigma):
            return np.concatenate([docking_path.choose_curvature(
                goals[rows], sigma[rows], known_goals, self.k_max, self.obstacles,
                self.gains.staging_distance + self.gains.approach_distance, self.reach)
                for rows in self._teams()])
        self.k_dock = choose(self.sigma)
        if self.obstacles is not None:
            # a docking path within the obstacle barrier's reach (there DOCK's pull is weak
            # against it): dock from the other side if that keeps more clearance, and enough
            own = self.clearance(goals)
            blocked = own < self.reach
            if np.any(blocked):
                k_other = choose(-self.sigma)
                other = self.clearance(goals, k_other, -self.sigma)
                better = blocked & (other > own) & (other >= self.clearances[-1])
                self.sigma = np.where(better, -self.sigma, self.sigma)
                self.k_dock = np.where(better, k_other, self.k_dock)

    def _teams(self):
        """Return each team's rows, a slice each."""
        size = self.team_size
        return [slice(start, start + size) for start in range(0, len(self.sigma), size)]

    def clearance(self, goals, k=None, sigma=None, extra=0.0):
        """Return each docking path's clearance from the obstacles, staged ``extra`` further."""
        k = self.k_dock if k is None else k
        sigma = self.sigma if sigma is None else sigma
        return docking_path.obstacle_clearance(goals, k, sigma, self.obstacles,
                                               self.gains.staging_distance + extra)

    def clear_ahead(self, goals, xi, q, rows):
        """
        Return which robots ``rows`` (N,) bool see their way along the docking path clear.

        The robot at ``q`` (N, >= 2) and its docking path from xi = sigma s (N,) on to the
        goal keep the clearance of the path's last staging_distance (at most the obstacle
        barrier's reach): in DOCK the line potential's pull, lam_d |s|, is weak against the
        barrier, so a robot beside an obstacle tracks its stretch on. Everyone without a map.
        """
        clear = np.ones(len(xi), dtype=bool)
        if self.obstacles is None or not np.any(rows):
            return clear
        wanted = np.minimum(self.clearance(goals[rows], self.k_dock[rows], self.sigma[rows]),
                            self.reach) - 1e-9
        ahead = docking_path.obstacle_clearance(goals[rows], self.k_dock[rows],
                                                self.sigma[rows], self.obstacles,
                                                np.abs(xi[rows]))
        clear[rows] = (ahead >= wanted) & (self.obstacles.clearance(q[rows, :2]) >= wanted)
        return clear

    def staging(self, goals):
        """Return the staging poses (N, 3): staging_distance + staging_extra behind the goals."""
        return self._behind_staging(goals, 0.0)

    def _behind_staging(self, goals, extra):
        """Return the docking paths' points (N, 3) ``extra`` [m] behind the staging poses."""
        back = self.gains.staging_distance + self.staging_extra + extra
        return docking_path.point(goals, self.k_dock, self.sigma, -self.sigma * back)

    def approach(self, goals):
        """
        Return the docking path's point approach_distance behind the staging pose (N, 3).

        Nearer (half as far, or the staging pose) where that point lacks the routes' widest
        clearance; a route round the obstacles ends there.
        """
        far, half, near = (self._behind_staging(goals, extra)
                           for extra in (self.gains.approach_distance,
                                         0.5 * self.gains.approach_distance, 0.0))

        def clear(p):
            return (self.obstacles.clearance(p[:, :2]) >= self.clearances[0])[:, None]
        point = np.where(clear(half), half, near)
        return np.where(clear(far), far, point)

    def push_back(self, push, goals):
        """Stage ``push`` (N,) bool push_back further back where the map lets it; return them."""
        g = self.gains
        push = push & (self.push_backs < g.max_push_backs)
        if np.any(push) and self.obstacles is not None:     # not into an obstacle's reach
            further = self.clearance(goals, extra=self.staging_extra + g.push_back)
            push = push & (further >= self.clearances[-1])
        self.staging_extra = self.staging_extra + g.push_back * push
        self.push_backs = self.push_backs + push
        return push

    def _check_goals(self, goals, rows):
        """List in ``unreachable`` the robots whose goal the map lets no car dock at."""
        at_goal = self.obstacles.clearance(goals[:, :2])
        path = self.clearance(goals)
        self.unreachable = {}
        for i in np.flatnonzero(rows):
            goal = ', '.join(f'{v:.2f}' for v in goals[i])
            if at_goal[i] < self.bump_a:
                why = (f'{at_goal[i]:.2f} m from an obstacle, closer than bump_a '
                       f'({self.bump_a:g} m), where the obstacle barrier holds it off')
            elif path[i] < self.clearances[-1]:
                why = (f'its docking path ({self.gains.staging_distance:g} m back, either side) '
                       f'passes {path[i]:.2f} m from an obstacle, closer than '
                       f'{self.clearances[-1]:g} m')
            else:
                continue
            self.unreachable[int(self.ids[i])] = f'goal ({goal}) is {why}'

    def describe(self, i):
        """Return a line on robot i's docking path, for a log."""
        k = self.k_dock[i]
        drive = 'forwards' if self.sigma[i] > 0 else 'in reverse'
        if k == 0.0:
            return f"docking {drive} along the goal's heading line"
        return (f'docking {drive} along an arc, k = {k:+.2f} 1/m: another goal lies within '
                f'{docking_path.CLEARANCE:g} m of the heading line')
