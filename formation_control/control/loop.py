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
Sampled-data control, shared by the simulator and the agent node.

At each sample the law computes the input from the state at that instant and the safety
filter cuts its speed (math S4.4); the input is then held (zero-order hold) while the model
integrates to the next sample, for at most H = hold_limit periods: past H the car stands
still until the next input.
"""
import numpy as np

from .. import controllers
from ..controllers.safety_filter import SafetyFilter
from ..controllers.slot_tracking import SlotTracker
from ..core import models, twist
from ..core.metrics import goal_errors, within_tolerance
from ..core.params import ConfigError


def refuse_unreachable(cfg, unreachable):
    """Raise a ConfigError naming the map file if ``unreachable`` (set_goals') names a goal."""
    if unreachable:
        robot, why = next(iter(unreachable.items()))
        raise ConfigError(f"map file {cfg.map}: robot {robot}'s {why}")


class ControlLoop:
    """
    N robots (those of one agent process, or all in the simulator) under one law.

    ``obstacles``: an OccupancyMap the safety filter keeps the robots clear of, or None.
    ``team_size``: the robots form independent teams of this many consecutive rows (default all;
    a batch of seeded runs, simulator.Simulation).
    """

    def __init__(self, cfg, initial_poses, goals=None, ids=None, obstacles=None, team_size=None):
        self.cfg = cfg
        self.model = models.make(cfg)
        self.state = self.model.initial(initial_poses)
        self.law = controllers.make(cfg, len(self.state), ids, obstacles, team_size)
        self.safety = SafetyFilter(cfg, obstacles) if cfg.safety_on else None
        # an external car steers only while it moves (math S1.1): it creeps the way it drove
        self.direction = np.ones(len(self.state)) if cfg.plant == 'external' else None
        self.goals, self.path = None, None
        self.slots = None           # with a path: the slots (N, 3) tracked at this sample
        self.has_goal = np.zeros(len(self.state), dtype=bool)
        self.nonfinite = np.zeros(len(self.state), dtype=bool)
        self.nonfinite_count = np.zeros(len(self.state), dtype=int)
        if goals is not None:
            self.set_goals(goals)

    @property
    def poses(self):
        """Return each robot's planar pose, (N, 3): x, y, theta."""
        return self.model.pose(self.state)

    @property
    def steering(self):
        return self.model.steering(self.state)

    def set_goals(self, goals, known_goals=None, rows=None):
        """
        Take new goals for ``rows`` (bool (N,), default all).

        ``goals`` (N, 3), the other rows ignored; ``known_goals`` (M, 2) the goal positions known
        besides (see Law.reset). A robot that never had a goal holds still. Return the law's
        ``unreachable``: {robot id: why} for goals the map lets no car dock at (they are still
        driven to, the safety filter keeping them clear of the obstacles).
        """
        n = len(self.state)
        rows = np.ones(n, dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
        goals = np.array(goals, dtype=float).reshape(n, 3)
        self.has_goal = self.has_goal | rows
        # a robot without a goal yet stands in for one at its own pose (its input is zero)
        old = self.poses if self.goals is None else self.goals
        self.goals = np.where(rows[:, None], goals, np.where(self.has_goal[:, None], old,
                                                             self.poses))
        self.law.reset(self.model.configuration(self.state), self.goals, known_goals, rows)
        return self.law.unreachable

    def set_path(self, path, offsets, known_offsets=None):
        """
        Drive in formation along ``path`` (formation_path.FormationPath) from now on.

        Row i's slot sits at ``offsets[i]`` (a, b) in the path's frame; ``known_offsets``
        (M, 2) every slot the law may know, the own included (default: the rows'). Before
        the path's start the robots dock at their first slots, while the centre moves they
        track their slots (slot_tracking.py, M25), once it stops they dock at their last
        slots: the pose law's goals switch at those instants (set_goals). Returns set_goals'
        ``unreachable`` for the last slots, the goals until the path says otherwise.
        """
        self.path, self.offsets = path, np.asarray(offsets, dtype=float)
        self.known_offsets = known_offsets
        self.tracker, self.phase = SlotTracker(self.cfg, self.law.barrier), None
        return self._slot_goals(np.inf)

    def _slot_goals(self, t):
        """Take the slots at time t as the pose law's goals (set_goals)."""
        known = self.known_offsets
        return self.set_goals(self.path.slots(t, self.offsets)[0],
                              None if known is None else self.path.slots(t, known)[0][:, :2])

    def _follow_path(self, t):
        """Switch the pose law's goals where the path's phase changes; whether it moves."""
        path = self.path
        phase = 'moving' if path.moving(t) else 'before' if t < path.start else 'end'
        if phase != self.phase and phase != 'moving':
            self._slot_goals(path.start if phase == 'before' else np.inf)
        self.phase = phase
        return phase == 'moving'

    def set_known_goals(self, known_goals):
        """Other robots' goal positions (M, 2) changed; the own goals are kept."""
        if self.goals is not None:
            self.law.replan(self.goals, known_goals)

    def set_obstacles(self, obstacles):
        """
        Take a (new) map's obstacles (an OccupancyMap, or None) for the law and the filter.

        The docking paths are replanned with the goals known so far; the caller replans again
        with the other robots' goals (set_known_goals), if it knows them.
        """
        self.law.use_map(obstacles)
        if self.safety is not None:
            self.safety.obstacles = obstacles
        if self.goals is not None:
            self.law.replan(self.goals)

    def control(self, t, nbrs):
        """
        Return the input for the current sample; zero for a robot without a goal.

        A robot whose input is not finite (two robots at one position, s = 0, or two equal
        goals, s_f = 0, make the potentials' gradient NaN) holds still instead: no
        non-finite value leaves the loop. While a path's centre moves the input is TRACK's
        and ``slots`` (N, 3) the slots it tracked at this sample (else None). ``nonfinite``
        marks those robots at this sample;
        ``nonfinite_count`` counts each robot's over the run. A car behind a twist (plant:
        external) that must steer at rest creeps (twist.creep). Then the safety filter, if
        on, cuts the speeds (M13), and the law hears what is applied, but no faster than it
        asked: a creeping car is at rest for the law's rest test.
        """
        moving = self.path is not None and self._follow_path(t)
        if self.goals is None:
            return np.zeros((len(self.state), 2))
        q = self.model.configuration(self.state)
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
            if moving:
                self.slots, speeds, rates = self.path.slots(t, self.offsets)
                u = self.tracker(q, self.slots, speeds, rates, nbrs)
            else:
                self.slots, u = None, self.law(t, q, self.goals, nbrs)
        u = np.where(self.has_goal[:, None], u, 0.0)
        self.nonfinite = ~np.all(np.isfinite(u), axis=1)
        self.nonfinite_count += self.nonfinite
        u = np.where(self.nonfinite[:, None], 0.0, u)
        asked = u[:, 0]
        if self.direction is not None:
            parked = within_tolerance(*goal_errors(self.poses, self.goals))
            u = twist.creep(u, self.direction, parked)
        if self.safety is not None:
            u = self.safety(self.state, u, nbrs)
        heard = u
        if self.direction is not None:
            self.direction = np.where(u[:, 0] == 0.0, self.direction, np.sign(u[:, 0]))
            # a creeping car is at rest for the law: it hears no more speed than it asked for
            heard = np.column_stack([np.where(np.abs(u[:, 0]) > np.abs(asked), asked, u[:, 0]),
                                     u[:, 1]])
        self.law.applied(t, heard, self.model.speed(self.state) if self.model.inertia else None)
        return u

    def safety_cuts(self, rows=slice(None)):
        """How many samples the safety filter cut the speed of ``rows``, 0 without one."""
        cuts = 0 if self.safety is None else self.safety.cuts
        return int(np.broadcast_to(cuts, len(self.state))[rows].sum())

    def advance(self, u, period=None):
        """
        Hold ``u`` for ``period`` seconds (default one control period).

        For at most the hold horizon H: past it the car stands still (V = omega = 0), or,
        with acceleration limits, brakes to a stop at max_deceleration (M1c).
        """
        cfg, model = self.cfg, self.model
        period = cfg.period if period is None else period
        held = min(period, cfg.hold_horizon)
        self.state = model.advance(self.state, u, held, cfg.integration_step)
        if period > held and model.inertia:           # past H the car brakes to a stop
            self.state = model.advance(self.state, np.zeros_like(u), period - held,
                                       cfg.integration_step)
