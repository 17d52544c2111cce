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
Which robots have gone silent: the supervisor's liveness watch, free of ROS.

Times are seconds on the supervisor's clock (sim time under use_sim_time). A robot is lost
when it has not been heard from for ``lost_after`` seconds, and back when heard again. No
one is judged before the run starts (the start waits for every agent, and a clock that
jumps when /clock first arrives says nothing of the robots); from the start, a robot never
heard counts as heard then. A watch that comes more than half of ``lost_after`` after the
previous one (the first, too) judges no one: the supervisor itself was stalled, and the
messages it has not yet taken in are no sign of a silent robot; silence is then counted
from the stall's end.
"""


class Liveness:
    """
    The last time each of ``n`` robots was heard, and who is lost.

    ``events`` lists every change [t, robot, 'lost' | 'back'], t the run time watch was given;
    ``back_at`` {robot: the time it was last heard again}.
    """

    def __init__(self, n, lost_after):
        self.lost_after = lost_after
        self.heard_at = [None] * n
        self.lost, self.events, self.back_at = set(), [], {}
        self.started_at = None
        self.watched_at = None
        self.resumed_at = None

    def heard(self, i, now):
        self.heard_at[i] = now

    def start(self, now):
        """Start the run at ``now``: silence counts from then on."""
        self.started_at = now

    def watch(self, now, run_time=None):
        """
        Judge every robot at ``now``; return the changes, [(robot, 'lost' | 'back')].

        Each change goes to ``events`` at ``run_time`` (default ``now``).
        """
        changes = self._judge(now)
        self.events += [[now if run_time is None else run_time, i, change]
                        for i, change in changes]
        return changes

    def _judge(self, now):
        if self.started_at is None:
            return []
        last, self.watched_at = self.watched_at, now
        if last is None or now - last > self.lost_after / 2:
            self.resumed_at = now
            return []
        changes = []
        for i, heard in enumerate(self.heard_at):
            if i in self.lost:        # back only when heard again
                if heard is not None and now - heard <= self.lost_after:
                    self.lost.discard(i)
                    self.back_at[i] = now
                    changes.append((i, 'back'))
                continue
            since = max(t for t in (heard, self.started_at, self.resumed_at) if t is not None)
            if now - since > self.lost_after:
                self.lost.add(i)
                changes.append((i, 'lost'))
        return changes

    def silent_since(self, since):
        """Return the robots lost now or heard again after going silent at ``since`` or later."""
        return self.lost | {i for i, at in self.back_at.items() if at >= since}
