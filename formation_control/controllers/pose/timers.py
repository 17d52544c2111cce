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
The `pose` law's clocks, per robot (N,), for the mode machine (controller.md, "Switches").

Since when each robot is in its mode, fast, moving and making progress towards its staging
pose. A robot's clocks start at the first sample after its goal came (``start``, ``begin``).
"""
import numpy as np

PROGRESS = 0.05     # m: a staging distance this much shorter counts as progress


class Timers:
    """
    The clocks of n robots; ``gains`` the law's gains (stuck_speed, creep_distance, creep_s).

    t_mode: the time the mode began; fast_at: the last time |V| >= stuck_speed; moved_at: the
    last time the robot was creep_distance from ``anchor``, where it had been; best_stage:
    the least staging distance in this STAGE, reached at best_at.
    """

    def __init__(self, gains, n):
        self.gains = gains
        self.t_mode, self.fast_at, self.moved_at = np.zeros(n), np.zeros(n), np.zeros(n)
        self.anchor = np.zeros((n, 2))
        self.best_stage, self.best_at = np.zeros(n), np.zeros(n)
        self.unclocked = np.ones(n, dtype=bool)

    def start(self, rows):
        """Start the clocks of ``rows`` (N,) bool at their next sample."""
        self.unclocked = self.unclocked | rows

    def begin(self, t, q):
        """Start the clocks due at this sample, at time t and the poses ``q``."""
        rows = self.unclocked
        if not np.any(rows):
            return
        for name in ('t_mode', 'fast_at', 'moved_at', 'best_at'):
            setattr(self, name, np.where(rows, t, getattr(self, name)))
        self.anchor = np.where(rows[:, None], q[:, :2], self.anchor)
        self.best_stage = np.where(rows, np.inf, self.best_stage)
        self.unclocked = np.zeros_like(rows)

    def entered(self, mask, t, stage):
        """``mask`` robots entered a mode at t; with ``stage`` (STAGE) their progress anew."""
        self.t_mode = np.where(mask, t, self.t_mode)
        if stage:
            self.restart_progress(mask, t)

    def heard(self, t, v):
        """Hear the speeds ``v`` (N,) applied at t: the fast clock."""
        self.fast_at = np.where(np.abs(v) >= self.gains.stuck_speed, t, self.fast_at)

    def restart_speed(self, mask, t):
        """Restart the speed clock of ``mask`` at t (after waiting slow on purpose)."""
        self.fast_at = np.where(mask, t, self.fast_at)

    def restart_progress(self, mask, t):
        """Restart the staging progress of ``mask`` at t (a new staging pose)."""
        self.best_stage = np.where(mask, np.inf, self.best_stage)
        self.best_at = np.where(mask, t, self.best_at)

    def no_progress(self, t, staging, e_stage):
        """
        Return how long (N,) [s] each robot has not come PROGRESS nearer its staging pose.

        ``staging`` (N,) bool: the robots in STAGE, whose progress ``e_stage`` (N,) is taken.
        """
        better = staging & (e_stage < self.best_stage - PROGRESS)
        self.best_stage = np.where(better, e_stage, self.best_stage)
        self.best_at = np.where(better, t, self.best_at)
        return t - self.best_at

    def stuck_for(self, t, q, creep_clock):
        """
        Return how long each robot has been stuck: slower than stuck_speed, or creeping.

        Creeping, with ``creep_clock`` (bool, for every robot): within creep_distance of one
        point for more than creep_s in this mode (rocking to and fro at a barrier's edge,
        S ~ 0, with |V| above stuck_speed at times). Otherwise (the polar STAGE without a
        map) the speed clock alone decides: in an open crowd a robot that waits while
        others pass rocks too, and counting it as stuck changed the tallies both ways.
        """
        moved = np.hypot(*(q[:, :2] - self.anchor).T) > self.gains.creep_distance
        self.anchor = np.where(moved[:, None], q[:, :2], self.anchor)
        self.moved_at = np.where(moved, t, self.moved_at)
        stuck = t - self.fast_at
        if not creep_clock:
            return stuck
        return np.maximum(stuck, t - np.maximum(self.moved_at, self.t_mode) - self.gains.creep_s)
