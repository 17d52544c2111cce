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

"""What the supervisor last heard of each robot and intruder: finite poses, valid telemetry."""
import numpy as np

from ..wire import TELEMETRY

PEERS_HEARD = TELEMETRY.index('peers_heard')
STAMPED = [TELEMETRY.index(name) for name in ('pose_time', 'x', 'y')]


class LastHeard:
    """
    The last pose (x, y, theta) and telemetry of n robots, the last pose of k intruders.

    None for each not heard yet.
    """

    def __init__(self, n, k):
        self.poses, self.telemetry = [None] * n, [None] * n
        self.intruders = [None] * k

    def ready(self):
        """Whether every agent was heard, and every agent hears all the others."""
        n = len(self.poses)
        return all(t is not None and t[PEERS_HEARD] >= n - 1 for t in self.telemetry)

    def team(self):
        """Return every robot's pose (N, 3), or None while one is not heard yet."""
        if any(p is None for p in self.poses):
            return None
        return np.array(self.poses)

    def stamped(self, since):
        """
        Return each robot's last telemetry position with its time, (N, 3), or None.

        Rows (t, x, y), t the agent's stamp less ``since`` [s] (the run's start on the same
        clock): where the robot was when it said so, not when it was heard.
        """
        if any(t is None for t in self.telemetry):
            return None
        rows = np.array([[t[k] for k in STAMPED] for t in self.telemetry], dtype=float)
        rows[:, 0] -= since
        return rows
