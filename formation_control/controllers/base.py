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

"""What every control law offers the simulator and the agent node."""


class Law:
    """
    A law for n robots: ``u = law(t, states, goals, neighbours)``, (N, 2) inputs.

    ``events`` lists mode switches (t, robot id, old, new) for the caller to log and clear;
    ``mode`` is each robot's mode index, or None for a law without modes.
    """

    name = ''
    mode = None
    obstacles = None        # an OccupancyMap (use_map), or None
    unreachable = {}        # {robot id: why} for goals it cannot reach; reset rebinds it

    def __init__(self, cfg, n, ids=None, team_size=None):
        self.cfg = cfg
        self.events = []
        # independent teams of `team_size` consecutive robots (a batch of seeded runs,
        # simulator.Simulation):
        # each knows only its own team's goals
        self.team_size = n if team_size is None else team_size

    def reset(self, states, goals, known_goals=None, rows=None):
        """
        Take new goals for ``rows`` (bool (N,), default all).

        The other rows keep their state. ``known_goals`` (M, 2): every goal position the law may
        know, its robots' own included (default: the rows of ``goals``).
        """

    def replan(self, goals, known_goals=None):
        """Other robots' goals changed (``known_goals`` as in reset); the robots' own did not."""

    def use_map(self, obstacles):
        """Take the map's obstacles (an OccupancyMap, or None) from the next sample on."""
        self.obstacles = obstacles

    def applied(self, t, u, speed=None):
        """
        Hear the inputs (N, 2) applied at time t, after the safety filter.

        ``speed`` (N,): the speed each car drives at, where it differs from u's V (a car
        with acceleration limits, M1c); None: u's V.
        """

    def plan(self, i=0):
        """Return a line on robot i's current plan, for a log; empty for a law without one."""
        return ''

    def stats(self, rows=slice(None)):
        """Return the law's counts over the run, summed over ``rows`` (default all robots)."""
        return {}
