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
max_switches per robot. The state it switches lives on the law (law.PoseController),
arrays (N,) over robots.
"""
import numpy as np

from ...core.potentials import wrap_angle
from ...core.route import segments_clear

STAGE, DOCK, BACKUP, YIELD = 0, 1, 2, 3
MODES = ('STAGE', 'DOCK', 'BACKUP', 'YIELD')
PROGRESS = 0.05     # m: a staging distance this much shorter counts as progress
ON_LINE = np.radians(30.0)  # a robot within this of a neighbour's heading line is on it


class ModeMachine:
    """The switches of the pose law (mixed into law.PoseController)."""

    def _transitions(self, t, q, goals, nbrs, ctx):
        mode, free = self.mode, self.switches < self.g.max_switches
        at_rest = np.abs(self.last_v) < self.g.rest_speed
        xi = self.sigma * ctx.s
        self.lower_at = np.where(ctx.lower_in_range, t, self.lower_at)
        # STAGE -> DOCK inside the funnel behind the goal
        g = self.g
        funnel = ((-(g.funnel_far + 2.0 * self.staging_extra) < xi) & (xi < -g.funnel_near)
                  & (np.abs(ctx.y) < g.funnel_slope * np.abs(xi))
                  & (np.abs(ctx.dth_path)
                     < np.minimum(g.funnel_turn, g.funnel_turn_per_m * np.abs(xi))))
        # along the shortest car path: only from its last stretch, the docking path itself
        on_last = ~self.tracking | (self.later == 0)
        self._enter((mode == STAGE) & funnel & on_last & free, DOCK, t)
        self._push_back(t, ctx)
        # DOCK: a cusp when at rest on the goal but not yet within tolerance; off the line
        on_goal = (ctx.e_goal < g.dock_position_tol) & (np.abs(ctx.dth) < g.dock_heading_tol)
        cusp = (self.mode == DOCK) & at_rest & (np.abs(ctx.s) < g.along_tol) & ~on_goal & free
        self.backups += cusp
        self.totals['backups'] += cusp
        # a 1.5 m backup corrects only a small offset: a larger one is staged again
        small = ((np.abs(ctx.y) <= g.backup_max_offset)
                 & (np.abs(ctx.dth_path) <= g.backup_max_turn))
        again = cusp & small & (self.backups <= g.max_backups)
        self._enter(again, BACKUP, t)
        self._enter(cusp & ~again, STAGE, t)
        off_line = (np.abs(ctx.y) > np.maximum(g.off_path, g.off_path_slope * np.abs(xi))) | \
            (np.abs(ctx.dth_path) > g.off_path_turn)
        # pushed aside while passing a neighbour is expected: the line is kept meanwhile
        self._enter((self.mode == DOCK) & off_line & ~ctx.sensed & free, STAGE, t)
        # BACKUP -> DOCK at the backup point, or stopped there
        x_back = -self.sigma * g.backup_distance
        back_done = ((np.abs(ctx.s - x_back) < g.backup_reached)
                     | (at_rest & (t - self.t_mode > g.backup_rest_s)))
        self._enter((self.mode == BACKUP) & back_done & free, DOCK, t)
        # YIELD: the deadlock tie-break
        in_yield = t - self.t_mode
        leave = (self.mode == YIELD) & (((in_yield >= g.yield_min_s) & ~ctx.lower_in_range)
                                        | (in_yield >= g.yield_max_s))
        self._enter(leave & free, STAGE, t)
        # it waited slow: its speed clock starts again, or it would be stuck at once
        self.fast_at = np.where(leave & free, t, self.fast_at)
        # the creep clock: with a map (a pillar jam's key robot can be out of the pillar's
        # reach) and along planned paths (a tracking robot rocks against a neighbour it has
        # priority over); controller.md, "Switches"
        slow = self._stuck_for(t, q, self.obstacles is not None or self.planned)
        stuck = ((self.mode != YIELD) & (slow > g.stuck_s) & ctx.near
                 & (ctx.distance_to_target(self) > g.stuck_min_distance))
        give_way = stuck & (ctx.lower_near | (slow > g.stuck_alone_s)) & free
        # alone and stalled far from the staging pose (the polar law's S ~ 0 off its target):
        # an arc forwards gives it another start
        stalled = ((self.mode == STAGE) & ~ctx.sensed & (slow > g.stuck_alone_s)
                   & (ctx.e_stage > g.staging_near) & free)
        give_way = give_way | stalled
        if np.any(give_way):
            self._yield(give_way, q, ctx, t)

    def _stuck_for(self, t, q, creep_clock):
        """
        Return how long each robot has been stuck: slower than stuck_speed, or creeping.

        Creeping, with ``creep_clock`` (bool, for every robot): within creep_distance of one
        point for more than creep_s in this mode (rocking to and fro at a barrier's edge,
        S ~ 0, with |V| above stuck_speed at times). Otherwise (the polar STAGE without a
        map) the speed clock alone decides: in an open crowd a robot that waits while
        others pass rocks too, and counting it as stuck changed the tallies both ways.
        """
        moved = np.hypot(*(q[:, :2] - self.anchor).T) > self.g.creep_distance
        self.anchor = np.where(moved[:, None], q[:, :2], self.anchor)
        self.moved_at = np.where(moved, t, self.moved_at)
        stuck = t - self.fast_at
        if not creep_clock:
            return stuck
        return np.maximum(stuck, t - np.maximum(self.moved_at, self.t_mode) - self.g.creep_s)

    def _enter(self, mask, mode, t):
        if not np.any(mask):
            return
        for i in np.flatnonzero(mask):
            self.events.append((t, int(self.ids[i]), MODES[self.mode[i]], MODES[mode]))
        self.mode = np.where(mask, mode, self.mode)
        self.t_mode = np.where(mask, t, self.t_mode)
        if mode == YIELD and self.obstacles is None:   # the arc is a way out (controller.md)
            self.rho = np.where(mask, 1.0, self.rho)
        self.switches += mask
        self.totals['mode_switches'] += mask
        if mode == STAGE:
            self.unrouted = self.unrouted | mask
            self.backups = np.where(mask, 0, self.backups)
            self.best_stage = np.where(mask, np.inf, self.best_stage)
            self.best_at = np.where(mask, t, self.best_at)

    def _push_back(self, t, ctx):
        """No progress for 4 s near the staging pose, no neighbour near: stage 2 m further back."""
        staging = self.mode == STAGE
        better = staging & (ctx.e_stage < self.best_stage - PROGRESS)
        self.best_stage = np.where(better, ctx.e_stage, self.best_stage)
        self.best_at = np.where(better, t, self.best_at)
        g = self.g
        push = (staging & (t - self.best_at > g.no_progress_s) & (ctx.e_stage < g.staging_near)
                & ~ctx.near & (self.push_backs < g.max_push_backs))
        if np.any(push) and self.obstacles is not None:     # not into an obstacle's reach
            further = self._path_clearance(ctx.goals, self.k_dock, self.sigma,
                                           self.staging_extra + g.push_back)
            push = push & (further >= self.clearances[-1])
        if np.any(push):
            self.staging_extra += g.push_back * push
            self.push_backs += push
            self.best_stage = np.where(push, np.inf, self.best_stage)
            self.best_at = np.where(push, t, self.best_at)
            self.totals['push_backs'] += push
            self.unrouted = self.unrouted | push

    def _yield(self, mask, q, ctx, t):
        """
        Yield: target the end of a circular arc to the right of the free direction.

        The free direction (free_direction) points away from the close neighbours and the
        nearest obstacle point, and off the heading line of a close robot the yielding one
        stands on; the arc has a chord of 3 m at -35 deg and a heading change of -70 deg,
        driven forwards or in reverse, whichever starts closer to the free direction.
        """
        free_dir = free_direction(q, ctx.others, ctx.nbrs, self.g.near, self.planned)
        sig = np.where(np.cos(free_dir - q[:, 2]) >= 0.0, 1.0, -1.0)
        target = _arc_end(self.g, q, free_dir, sig, 1.0)
        if self.obstacles is not None:
            # the arc to the left where the right one runs into an obstacle's reach; else none
            right = self._arc_clear(q, target, mask)
            left_target = _arc_end(self.g, q, free_dir, sig, -1.0)
            left = self._arc_clear(q, left_target, mask & ~right)
            target = np.where(left[:, None], left_target, target)
            mask = mask & (right | left)
        self.yield_target = np.where(mask[:, None], target, self.yield_target)
        self.yield_sigma = np.where(mask, sig, self.yield_sigma)
        self.totals['yields'] += mask
        self._enter(mask, YIELD, t)

    def _arc_clear(self, q, target, rows):
        """Return, for ``rows``, whether the chord to the yield target keeps enough clearance."""
        clear = np.zeros(len(q), dtype=bool)
        if np.any(rows):
            clear[rows] = segments_clear(self.obstacles, q[rows, :2], target[rows, :2],
                                         self.clearances[-1])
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
