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
The `pose` law's mode machine (controller.md, "Switches").

Per robot STAGE, DOCK, BACKUP or YIELD, switched by the sample's geometry; at most
max_switches per robot. Arrays (N,) over robots.
"""
import numpy as np

from .timers import Timers
from ...core.potentials import wrap_angle
from ...core.route import segments_clear

STAGE, DOCK, BACKUP, YIELD = 0, 1, 2, 3
MODES = ('STAGE', 'DOCK', 'BACKUP', 'YIELD')
ON_LINE = np.radians(30.0)  # a robot within this of a neighbour's heading line is on it


class ModeMachine:
    """
    The modes of n robots (``ids``), their clocks (``timers``) and YIELD's targets.

    ``gains`` the law's gains; ``docking`` the robots' Docking (a push-back moves its staging
    pose). ``events`` lists the switches (t, robot id, old, new) for the caller to log and
    clear; ``counts`` each robot's mode_switches, yields, backups and push_backs over the
    run; ``fresh`` marks the robots whose STAGE began anew since their route or plan.
    """

    def __init__(self, gains, n, ids, docking, events):
        self.gains, self.ids, self.docking, self.events = gains, ids, docking, events
        self.timers = Timers(gains, n)
        self.mode, self.switches = np.full(n, STAGE), np.zeros(n, dtype=int)
        self.backups = np.zeros(n, dtype=int)
        self.yield_target, self.yield_sigma = np.zeros((n, 3)), np.ones(n)
        self.fresh = np.ones(n, dtype=bool)
        self.counts = {key: np.zeros(n, dtype=int) for key in
                       ('mode_switches', 'yields', 'backups', 'push_backs')}

    def reset(self, rows):
        """Put ``rows`` (N,) bool in STAGE with no switches yet; their clocks start anew."""
        self.mode = np.where(rows, STAGE, self.mode)
        self.switches = np.where(rows, 0, self.switches)
        self.backups = np.where(rows, 0, self.backups)
        self.yield_sigma = np.where(rows, 1.0, self.yield_sigma)
        self.yield_target = np.where(rows[:, None], 0.0, self.yield_target)
        self.fresh = self.fresh | rows
        self.timers.start(rows)

    def take_fresh(self):
        """Return the STAGE robots due a new route or plan, (N,) bool; they are no longer."""
        due = self.fresh & (self.mode == STAGE)
        self.fresh = self.fresh & ~due
        return due

    def switch(self, t, q, goals, sample, on_last, at_rest, on_paths):
        """
        Take each robot's switches at time t; return who entered YIELD, (N,) bool.

        ``sample`` the SampleGeometry; ``on_last`` (N,) bool: on no stretch or on its plan's
        last; ``at_rest`` (N,) bool; ``on_paths``: STAGE drives along planned paths.
        """
        g, docking, timers = self.gains, self.docking, self.timers
        free = self.switches < g.max_switches
        xi = docking.sigma * sample.s
        # STAGE -> DOCK inside the funnel behind the goal
        funnel = ((-(g.funnel_far + 2.0 * docking.staging_extra) < xi) & (xi < -g.funnel_near)
                  & (np.abs(sample.y) < g.funnel_slope * np.abs(xi))
                  & (np.abs(sample.dth_path)
                     < np.minimum(g.funnel_turn, g.funnel_turn_per_m * np.abs(xi))))
        # along the shortest car path: only from its last stretch, the docking path itself
        enter = (self.mode == STAGE) & funnel & on_last & free
        self.enter(enter & docking.clear_ahead(goals, xi, q, enter), DOCK, t)
        self._push_back(t, goals, sample)
        # DOCK: a cusp when at rest on the goal but not yet within tolerance; off the line
        on_goal = ((sample.e_goal < g.dock_position_tol)
                   & (np.abs(sample.dth) < g.dock_heading_tol))
        cusp = ((self.mode == DOCK) & at_rest & (np.abs(sample.s) < g.along_tol) & ~on_goal
                & free)
        self.backups += cusp
        self.counts['backups'] += cusp
        # a 1.5 m backup corrects only a small offset: a larger one is staged again
        small = ((np.abs(sample.y) <= g.backup_max_offset)
                 & (np.abs(sample.dth_path) <= g.backup_max_turn))
        again = cusp & small & (self.backups <= g.max_backups)
        self.enter(again, BACKUP, t)
        self.enter(cusp & ~again, STAGE, t)
        off_line = ((np.abs(sample.y) > np.maximum(g.off_path, g.off_path_slope * np.abs(xi)))
                    | (np.abs(sample.dth_path) > g.off_path_turn))
        # pushed aside while passing a neighbour is expected: the line is kept meanwhile
        self.enter((self.mode == DOCK) & off_line & ~sample.sensed & free, STAGE, t)
        # BACKUP -> DOCK at the backup point, or stopped there
        x_back = -docking.sigma * g.backup_distance
        back_done = ((np.abs(sample.s - x_back) < g.backup_reached)
                     | (at_rest & (t - timers.t_mode > g.backup_rest_s)))
        self.enter((self.mode == BACKUP) & back_done & free, DOCK, t)
        # YIELD: the deadlock tie-break
        in_yield = t - timers.t_mode
        leave = (self.mode == YIELD) & (((in_yield >= g.yield_min_s) & ~sample.lower_in_range)
                                        | (in_yield >= g.yield_max_s))
        self.enter(leave & free, STAGE, t)
        # it waited slow: its speed clock starts again, or it would be stuck at once
        timers.restart_speed(leave & free, t)
        # the creep clock: with a map (a pillar jam's key robot can be out of the pillar's
        # reach) and along planned paths (a tracking robot rocks against a neighbour it has
        # priority over); controller.md, "Switches"
        slow = timers.stuck_for(t, q, docking.obstacles is not None or on_paths)
        stuck = ((self.mode != YIELD) & (slow > g.stuck_s) & sample.near
                 & (self._distance_to_target(sample) > g.stuck_min_distance))
        give_way = stuck & (sample.lower_near | (slow > g.stuck_alone_s)) & free
        # alone and stalled far from the staging pose (the polar law's S ~ 0 off its target):
        # an arc forwards gives it another start
        stalled = ((self.mode == STAGE) & ~sample.sensed & (slow > g.stuck_alone_s)
                   & (sample.e_stage > g.staging_near) & free)
        give_way = give_way | stalled
        if not np.any(give_way):
            return np.zeros(len(q), dtype=bool)
        return self._yield(give_way, q, sample, t, on_paths)

    def _distance_to_target(self, sample):
        mode = self.mode
        return np.where(mode == STAGE, sample.e_stage, np.where(
            mode == DOCK, sample.e_goal, np.where(
                mode == BACKUP, np.abs(sample.s + self.docking.sigma * self.gains.backup_distance),
                np.inf)))

    def enter(self, mask, mode, t):
        """Switch the robots ``mask`` (N,) bool to ``mode`` at time t."""
        if not np.any(mask):
            return
        for i in np.flatnonzero(mask):
            self.events.append((t, int(self.ids[i]), MODES[self.mode[i]], MODES[mode]))
        self.mode = np.where(mask, mode, self.mode)
        self.timers.entered(mask, t, mode == STAGE)
        self.switches += mask
        self.counts['mode_switches'] += mask
        if mode == STAGE:
            self.fresh = self.fresh | mask
            self.backups = np.where(mask, 0, self.backups)

    def _push_back(self, t, goals, sample):
        """No progress for 4 s near the staging pose, no neighbour near: stage 2 m further back."""
        g, staging = self.gains, self.mode == STAGE
        stalled = self.timers.no_progress(t, staging, sample.e_stage) > g.no_progress_s
        push = self.docking.push_back(
            staging & stalled & (sample.e_stage < g.staging_near) & ~sample.near, goals)
        if np.any(push):
            self.timers.restart_progress(push, t)
            self.counts['push_backs'] += push
            self.fresh = self.fresh | push

    def _yield(self, mask, q, sample, t, on_paths):
        """
        Yield: target the end of a circular arc to the right of the free direction.

        The free direction (free_direction) points away from the close neighbours and the
        nearest obstacle point, and off the heading line of a close robot the yielding one
        stands on (45 degrees off with ``on_paths``); the arc has a chord of 3 m at -35 deg and
        a heading change of -70 deg, driven forwards or in reverse, whichever starts closer
        to the free direction; with a map the arc to the left where the right one lacks the
        clearance, and where both do the robot stages anew from where it is. Return who
        yields.
        """
        free_dir = free_direction(q, sample.others, sample.nbrs, self.gains.near, on_paths)
        sig = np.where(np.cos(free_dir - q[:, 2]) >= 0.0, 1.0, -1.0)
        target = _arc_end(self.gains, q, free_dir, sig, 1.0)
        if self.docking.obstacles is not None:
            # the arc to the left where the right one runs into an obstacle's reach; else none
            right = self._arc_clear(q, target, mask)
            left_target = _arc_end(self.gains, q, free_dir, sig, -1.0)
            left = self._arc_clear(q, left_target, mask & ~right)
            target = np.where(left[:, None], left_target, target)
            # boxed in by an obstacle: stage anew from here (a new plan or route)
            boxed = mask & ~(right | left)
            self.enter(boxed, STAGE, t)
            self.timers.restart_speed(boxed, t)
            mask = mask & (right | left)
        self.yield_target = np.where(mask[:, None], target, self.yield_target)
        self.yield_sigma = np.where(mask, sig, self.yield_sigma)
        self.counts['yields'] += mask
        self.enter(mask, YIELD, t)
        return mask

    def _arc_clear(self, q, target, rows):
        """Return, for ``rows``, whether the chord to the yield target keeps enough clearance."""
        clear = np.zeros(len(q), dtype=bool)
        if np.any(rows):
            clear[rows] = segments_clear(self.docking.obstacles, q[rows, :2], target[rows, :2],
                                         self.docking.clearances[-1])
        return clear


def free_direction(q, others, nbrs, near, step_away=False):
    """
    Return the direction (N,) [rad] a yielding robot moves off to.

    The sum of one unit vector per point of ``others`` (pos (N, K', 2), mask; the neighbours
    ``nbrs`` first, then any obstacle point) within ``near``: away from it, except for a
    neighbour on whose heading line (ahead or behind, within ON_LINE) the robot stands:
    fleeing it would keep the robot on its way, so the robot steps off its line, square to
    it, on the side it is on (to the neighbour's left when exactly on the line); with
    ``step_away`` (STAGE along planned paths) half square and half away from it (45 degrees
    off the line when on it). With nothing within ``near``: the robot's heading.
    """
    d = others.pos - q[:, None, :2]
    dist = np.hypot(d[..., 0], d[..., 1])
    close = others.mask & (dist < near)
    push = np.where(close[..., None], -d / np.maximum(dist, 1e-9)[..., None], 0.0)
    k = nbrs.pos.shape[1]
    heading = np.stack([np.cos(nbrs.theta), np.sin(nbrs.theta)], axis=-1)
    cross = heading[..., 0] * -d[:, :k, 1] + heading[..., 1] * d[:, :k, 0]  # my side of it
    on_line = close[:, :k] & (np.abs(cross) < np.sin(ON_LINE) * dist[:, :k])
    left = np.stack([-heading[..., 1], heading[..., 0]], axis=-1)
    aside = np.where((cross >= 0.0)[..., None], left, -left)
    if step_away:
        aside = (aside + push[:, :k]) / np.sqrt(2.0)
    push[:, :k] = np.where(on_line[..., None], aside, push[:, :k])
    away = np.sum(push, axis=1)
    alone = ~np.any(close, axis=1)          # nothing close: on along the robot's heading
    return np.where(alone, q[:, 2], np.arctan2(away[:, 1], away[:, 0]))


def _arc_end(g, q, free_dir, sig, side):
    """
    Return the yield arc's end pose (N, 3), to the right (side 1) or left (-1) of free_dir.

    Chord g.yield_chord at side * g.yield_chord_angle, heading change side * g.yield_turn,
    driven in direction sig (``g`` the law's gains).
    """
    flip = np.where(sig < 0, np.pi, 0.0)
    chord = free_dir + side * g.yield_chord_angle
    return np.column_stack([q[:, 0] + g.yield_chord * np.cos(chord),
                            q[:, 1] + g.yield_chord * np.sin(chord),
                            wrap_angle(free_dir + side * g.yield_turn - flip)])
