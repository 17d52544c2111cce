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
The `pose` law: every car reaches its full goal pose, without collision (math S4.3).

A hybrid law: a per-robot mode machine (STAGE, DOCK, BACKUP, YIELD; modes.py) over one
common barrier beta_ij = h(s)/s^2. In every mode the speed comes from the speed lemma
(M9), V = sigma c rho mu tanh(g S) with S = dPhi_m/dp . (cos th, sin th) + dPhi_m/dth
tan(phi)/d, so V S <= 0 whatever the steering: inside a mode Phi_m cannot increase and the
barrier keeps robots apart. The step limiter mu, the chatter damper rho and, on a path, the
steering readiness nu only shrink |V|.
Each sample's geometry (targets, speed function, steering) is geometry.py's; the gains are
gains.py's. With a map (math S4.5) the barrier has an obstacle term (M15) and STAGE follows a
route round the obstacles (M16).
"""
import numpy as np

from . import tracking
from .gains import for_car
from .geometry import SampleGeometry, steering_rate
from .modes import ModeMachine, STAGE
from .. import docking_path
from ..base import Law
from ...core import route
from ...core.chained_form import goal_frame
from ...core.dynamics import bicycle_flow
from ...core.potentials import wrap_angle
from ...core.route import Router


END_REACH = 0.1        # m: a stretch is driven when its end is this near
OFF_PATH = 1.0         # m: pushed this far off its stretch, a robot plans again
MAX_REPLANS = 12       # per STAGE
MIN_STRETCH = 0.3      # m: a shorter first stretch of a plan is skipped


class PoseController(ModeMachine, Law):
    """Design B of math S4.3, vectorised over robots; ``ids`` are the robots' ids."""

    name = 'pose'

    def __init__(self, cfg, n, ids=None, team=None):
        super().__init__(cfg, n, ids, team)
        self.ids = np.arange(n) if ids is None else np.asarray(ids)
        self.g = for_car(cfg)
        # rho recovers by self.g.rho_growth per self.g.rho_sample of time, whatever the rate
        self.rho_growth = self.g.rho_growth ** (cfg.period / self.g.rho_sample)
        self.braking = cfg.acceleration_limits[1]     # b of (M1c), inf: the car stops at once
        # a car that brakes reverses through rest: a reversal from below rest_speed is no
        # chatter (for a car that stops at once every one counts: the pillars tally needs it)
        self.chatter_speed = self.g.rest_speed if np.isfinite(self.braking) else 0.0
        # counts per robot over the run (stats)
        self.totals = {key: np.zeros(n, dtype=int) for key in
                       ('mode_switches', 'yields', 'backups', 'push_backs', 'limited_steps',
                        'plans')}
        # per-robot state (N,): the mode machine's, and the timers of modes.ModeMachine
        self.mode, self.switches = np.full(n, STAGE), np.zeros(n, dtype=int)
        self.staging_extra, self.push_backs = np.zeros(n), np.zeros(n, dtype=int)
        self.backups = np.zeros(n, dtype=int)
        self.rho, self.last_v = np.ones(n), np.zeros(n)          # chatter damper
        self.driven = np.zeros(n)                 # the car's speed (M1c), for the steering
        self.last_t, self.recent_hold = None, cfg.period           # the step limiter's
        self.sigma, self.yield_sigma = np.ones(n), np.ones(n)    # drive directions
        self.yield_target = np.zeros((n, 3))
        self.t_mode, self.fast_at, self.lower_at = np.zeros(n), np.zeros(n), np.zeros(n)
        self.best_stage, self.best_at = np.zeros(n), np.zeros(n)
        self.unclocked = np.ones(n, dtype=bool)
        self.anchor, self.moved_at = np.zeros((n, 2)), np.zeros(n)   # the creep clock
        # routes round the map's obstacles (M16, math S4.5): each robot's polyline to its
        # approach point (use_map), how far along it is, the direction it drives it in
        self.unreachable = {}
        self.use_map(None)
        self.along, self.route_sigma = np.zeros(n), np.ones(n)
        # STAGE along the shortest car path (stage_path reeds_shepp, tracking.py): whether
        # a robot tracks a stretch (set by use_map), the stretch (N, S, 5), its direction,
        # how many follow it (stretches_left: the list of each robot's), how often it missed
        # its plan
        self.track_dir = np.ones(n)
        self.track_array, self.later = np.zeros((n, 1, 5)), np.zeros(n, dtype=int)
        self.replans, self.stretches_left = np.zeros(n, dtype=int), [[] for _ in range(n)]
        # the clearances a route tries, widest first; the last is the least a path keeps
        self.clearances = (cfg.bump_b, cfg.bump_a, 0.5 * cfg.bump_a)
        self.reset(np.zeros((n, 4)), np.zeros((n, 3)))

    def reset(self, q, goals, known_goals=None, rows=None):
        """
        Take new goals for ``rows`` (default all).

        Each gets its drive direction sigma (forwards if behind the goal line), its docking path
        (clear of the ``known_goals`` of others, default the rows of ``goals``) and STAGE; their
        timers start at the next sample.
        """
        rows = np.ones(len(q), dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
        along = goal_frame(q, goals)[0]
        self.sigma = np.where(rows, np.where(along < 0.0, 1.0, -1.0), self.sigma)
        self.replan(goals, known_goals)
        self.mode = np.where(rows, STAGE, self.mode)
        self.switches = np.where(rows, 0, self.switches)
        self.staging_extra = np.where(rows, 0.0, self.staging_extra)
        self.push_backs = np.where(rows, 0, self.push_backs)
        self.backups = np.where(rows, 0, self.backups)
        self.rho = np.where(rows, 1.0, self.rho)
        self.last_v = np.where(rows, 0.0, self.last_v)
        self.driven = np.where(rows, 0.0, self.driven)
        self.yield_sigma = np.where(rows, 1.0, self.yield_sigma)
        self.yield_target = np.where(rows[:, None], 0.0, self.yield_target)
        self.unclocked = self.unclocked | rows
        self.unrouted = self.unrouted | rows
        if self.obstacles is not None:
            self._check_goals(goals, rows)

    def replan(self, goals, known_goals=None):
        """Plan the docking paths, clear of the other known goals; modes are kept."""
        # bent paths use at most half the steering limit: the rest is for tracking
        k_max = 0.5 * self.cfg.max_curvature

        def choose(sigma):
            return np.concatenate([docking_path.choose_curvature(
                goals[team], sigma[team], known_goals, k_max, self.obstacles,
                self.g.staging_distance + self.g.approach_distance, self.cfg.obstacle_bump[1])
                for team in self._teams()])
        self.k_dock = choose(self.sigma)
        if self.obstacles is not None:
            # a docking path into an obstacle's reach: dock from the other side if that is clear
            blocked = self._path_clearance(goals, self.k_dock, self.sigma) < self.clearances[-1]
            if np.any(blocked):
                k_other = choose(-self.sigma)
                better = blocked & (self._path_clearance(goals, k_other, -self.sigma)
                                    >= self.clearances[-1])
                self.sigma = np.where(better, -self.sigma, self.sigma)
                self.k_dock = np.where(better, k_other, self.k_dock)

    @property
    def planned(self):
        """
        Whether STAGE drives along planned paths: stage_path reeds_shepp, and no map.

        The steering readiness nu on a path, the creep clock for every robot, the 45-degree
        step-off and the step limiter's recent-hold horizon (M9a) go with it. With a map
        STAGE follows a route round the obstacles (M16) by the polar law, whatever
        stage_path says, and the map may come later (use_map: an agent's map topic).
        """
        return self.cfg.stage_path == 'reeds_shepp' and self.obstacles is None

    def _intruder_close(self, q, nbrs):
        """
        Return which robots sense an intruder within the barrier's reach b, (N,) bool.

        It ignores the team, so the chatter damper does not hold such a robot: damped after
        rocking in a crowd (rho ~ 1e-3), a robot crawled at 2 cm/s while an intruder ran
        into it from behind.
        """
        gap = nbrs.pos - q[:, None, :2]
        close = np.hypot(gap[..., 0], gap[..., 1]) < self.cfg.bump[1]
        return np.any(nbrs.mask & (nbrs.ids >= self.cfg.num_robots) & close, axis=1)

    def _teams(self):
        """Return each team's rows, a slice each."""
        return [slice(start, start + self.team) for start in range(0, len(self.mode), self.team)]

    def use_map(self, obstacles):
        """
        Take a (new) map: every STAGE robot routes anew; replan redoes the docking paths.

        A stretch of a shortest car path planned before the map came is dropped: it may run
        through an obstacle, and STAGE follows routes from now on.
        """
        self.obstacles, self.router = obstacles, None
        # each robot's polyline (K_i, 2) or None, and all of them padded (N, K, 2)
        self.routes, self.route_array = [None] * len(self.mode), None
        self.unrouted = np.ones(len(self.mode), dtype=bool)
        self.tracking = np.zeros(len(self.mode), dtype=bool)

    def _path_clearance(self, goals, k, sigma, extra=0.0):
        return docking_path.obstacle_clearance(goals, k, sigma, self.obstacles,
                                               self.g.staging_distance + extra)

    def _check_goals(self, goals, rows):
        """List in ``unreachable`` the robots whose goal the map lets no car dock at."""
        at_goal = self.obstacles.clearance(goals[:, :2])
        path = self._path_clearance(goals, self.k_dock, self.sigma)
        self.unreachable = {}
        for i in np.flatnonzero(rows):
            goal = ', '.join(f'{v:.2f}' for v in goals[i])
            if at_goal[i] < self.cfg.bump_a:
                why = (f'{at_goal[i]:.2f} m from an obstacle, closer than bump_a '
                       f'({self.cfg.bump_a:g} m), where the obstacle barrier holds it off')
            elif path[i] < self.clearances[-1]:
                why = (f'its docking path ({self.g.staging_distance:g} m back, either side) '
                       f'passes {path[i]:.2f} m from an obstacle, closer than '
                       f'{self.clearances[-1]:g} m')
            else:
                continue
            self.unreachable[int(self.ids[i])] = f'goal ({goal}) is {why}'

    def plan(self, i=0):
        k = self.k_dock[i]
        drive = 'forwards' if self.sigma[i] > 0 else 'in reverse'
        if k == 0.0:
            return f"docking {drive} along the goal's heading line"
        return (f'docking {drive} along an arc, k = {k:+.2f} 1/m: another goal lies within '
                f'{docking_path.CLEARANCE:g} m of the heading line')

    def _start_clocks(self, t, q):
        """
        Start the timers of the robots reset since the last sample.

        They are the time in the mode, the last time |V| >= stuck_speed (fast_at), the last time
        the robot was creep_distance from where it had been (moved_at, from anchor), the last
        time a lower-id robot was within R (lower_at), and the staging progress (best_stage,
        best_at).
        """
        rows = self.unclocked
        self.t_mode = np.where(rows, t, self.t_mode)
        self.fast_at = np.where(rows, t, self.fast_at)
        self.moved_at = np.where(rows, t, self.moved_at)
        self.anchor = np.where(rows[:, None], q[:, :2], self.anchor)
        self.lower_at = np.where(rows, -np.inf, self.lower_at)
        self.best_stage = np.where(rows, np.inf, self.best_stage)
        self.best_at = np.where(rows, t, self.best_at)
        self.unclocked = np.zeros_like(rows)

    # -- the law -------------------------------------------------------------------------
    def __call__(self, t, q, goals, nbrs):
        if np.any(self.unclocked):
            self._start_clocks(t, q)
        if self.planned:
            self._observe_hold(t)
        ctx = SampleGeometry(self, q, goals, nbrs)
        if self.obstacles is not None:
            self._follow_routes(q, ctx)
        elif self.planned:
            self._follow_stretches(q, ctx)
        self._transitions(t, q, goals, nbrs, ctx)
        ctx.targets(self)
        s0 = ctx.speed_function(q, current=True)
        base = -self.cfg.gain_c * ctx.sign * np.tanh(ctx.gain * s0)
        alternate = (base * self.last_v < 0.0) & (np.abs(self.last_v) >= self.chatter_speed)
        self.rho = np.where(alternate, 0.5 * self.rho,
                            np.minimum(1.0, self.rho_growth * self.rho))
        self.rho = np.where(self._intruder_close(q, nbrs), 1.0, self.rho)
        v = self.rho * base
        # a car that brakes still rolls the other way: steer for the way it rolls (M1c)
        phi_d = ctx.steering(np.where(self.driven * v < 0.0, self.driven, v)
                             if np.isfinite(self.braking) else v)
        omega = steering_rate(phi_d, q[:, 3], self.cfg.gain_c, self.g.k_phi,
                              self.cfg.hold_horizon)
        if self.planned:
            v = np.where(ctx.line, v * self._readiness(phi_d, q[:, 3]), v)
        v = v * self._step_limit(q, v, omega, s0, ctx)
        if np.isfinite(self.braking):
            v = self._brake_curve(v, ctx)
        return np.column_stack([v, omega])

    def _brake_curve(self, v, ctx):
        """
        Cut |V| on a line to sqrt(b d), d the distance to the line's end (M9b).

        The speed from which braking at b / 2 stops at the line's end (a cusp or the goal):
        a car that brakes at b cannot stop where the law's V = 0 would, and overshoots the
        docking tolerance; half of b leaves the lag of one sample's ramp room.
        """
        along = ctx.line_frame[0]
        cap = np.sqrt(self.braking * np.abs(along - ctx.x_star))
        return np.where(ctx.line, np.clip(v, -cap, cap), v)

    def _follow_routes(self, q, ctx):
        """
        Route the robots that (re-)entered STAGE, and move their route targets on (M16).

        A STAGE robot with a route targets the route's point self.g.route_lookahead further along
        than its own projection on it (which only moves forwards), with the heading of the
        robot's bearing to it (vth = 0 in M10: the polar law pursues the point), driven forwards
        or in reverse, whichever its heading at the route's start is closer to. Within
        self.g.route_lookahead of the route's end the route is done: the staging pose itself is
        the target (in the docking direction sigma).
        """
        self._plan_routes(q, ctx)
        routed = (self.mode == STAGE) & np.array([r is not None for r in self.routes])
        if np.any(routed):
            lines = self.route_array[routed]
            along = np.maximum(self.along[routed], route.project(lines, q[routed, :2]))
            self.along[routed] = along
            done = along + self.g.route_lookahead >= route.arc_lengths(lines)[:, -1]
            for i in np.flatnonzero(routed)[done]:
                self.routes[i] = None             # at the route's end: the staging pose
            routed[routed] = ~done
        target, sigma = ctx.staging.copy(), self.sigma.copy()
        if np.any(routed):
            xy = route.point_at(self.route_array[routed],
                                self.along[routed] + self.g.route_lookahead)
            sigma[routed] = self.route_sigma[routed]
            # heading as seen from the robot (vth = 0): the polar law pursues the point
            bearing = np.arctan2(xy[:, 1] - q[routed, 1], xy[:, 0] - q[routed, 0])
            target[routed] = np.column_stack(
                [xy, wrap_angle(bearing + np.where(sigma[routed] > 0, 0.0, np.pi))])
        ctx.route_target, ctx.route_sigma, ctx.routed = target, sigma, routed

    def _follow_stretches(self, q, ctx):
        """
        Plan the shortest car path of the robots that (re-)entered STAGE; move on at its cusps.

        At a stretch's end (within END_REACH, or past it) the robot tracks the next stretch of
        its plan. Pushed farther than OFF_PATH from its stretch, or at its plan's end still in
        STAGE (it missed the DOCK funnel), it plans again from where it is, at most
        MAX_REPLANS times per STAGE; after that the polar law takes over.
        """
        staging = self.mode == STAGE
        self.tracking &= staging
        fresh = self.unrouted & staging
        self.unrouted &= ~fresh
        self.replans[fresh] = 0
        anew, move_on = fresh, np.zeros(len(q), dtype=bool)
        if np.any(self.tracking):
            s, y, _, _ = tracking.frame(self.track_array, q)
            off = np.abs(y) > OFF_PATH
            done = self.tracking & ~fresh & ((np.abs(s) < END_REACH)
                                             | (s * self.track_dir > 0.0) | off)
            self.tracking &= ~done
            move_on = done & ~off & (self.later > 0)
            missed = done & ~move_on
            self.replans += missed
            anew = fresh | (missed & (self.replans <= MAX_REPLANS))
        fresh_rows = np.flatnonzero(anew)
        planned = dict(zip(fresh_rows, self._plan_stretches(fresh_rows, q, ctx)))
        planned.update({i: self._next_stretch(i) for i in np.flatnonzero(move_on)})
        if planned:                       # the team's stretches padded once per sample
            self.track_array = tracking.pad([planned.get(j, self.track_array[j])
                                             for j in range(len(q))])

    def _plan_stretches(self, rows, q, ctx):
        """Plan the stretches of robots ``rows`` from their poses (tracking.plans); their first."""
        if not len(rows):
            return []
        plans = tracking.plans(q[rows, :3], ctx.goals[rows], self.k_dock[rows], self.sigma[rows],
                               self.g.join_distance + self.staging_extra[rows],
                               self.cfg.turning_radius)
        self.totals['plans'][rows] += 1
        firsts = []
        for i, stretches in zip(rows, plans):
            while len(stretches) > 1 and tracking.length(stretches[0][0]) < MIN_STRETCH:
                stretches = stretches[1:]         # a wiggle shorter than this is not driven
            self.stretches_left[i] = stretches
            firsts.append(self._next_stretch(i))
        return firsts

    def _next_stretch(self, i):
        """Take robot i's next planned stretch: track it; return its segments."""
        first, self.track_dir[i] = self.stretches_left[i].pop(0)
        self.later[i], self.tracking[i] = len(self.stretches_left[i]), True
        return first

    def _plan_routes(self, q, ctx):
        """Route the robots that (re-)entered STAGE; keep every route padded in route_array."""
        if self.router is None:
            self.router = Router(self.obstacles)
        replanned = np.flatnonzero(self.unrouted & (self.mode == STAGE))
        for i in replanned:
            polyline = self.routes[i] = self._route(q[i, :2], ctx.approach[i, :2])
            self.along[i] = 0.0
            self.unrouted[i] = False
            if polyline is not None:
                first = np.arctan2(*(polyline[1] - polyline[0])[::-1])
                self.route_sigma[i] = 1.0 if np.cos(first - q[i, 2]) >= 0.0 else -1.0
        lines = [np.zeros((2, 2)) if r is None else r for r in self.routes]
        longest = max(len(line) for line in lines)
        if self.route_array is None or self.route_array.shape[1] != longest:
            self.route_array = route.pad(lines)
        elif replanned.size:                     # the same padded length: the new rows only
            self.route_array[replanned] = route.pad([lines[i] for i in replanned], longest)

    def _route(self, start, approach):
        """
        Return a polyline (K, 2) from ``start`` to ``approach`` round the obstacles, or None.

        ``approach``: the docking path's point self.g.approach_distance behind the staging pose,
        from where the polar law takes over as in open space. None where the straight line
        to it keeps the widest of self.clearances (the polar law drives as in open space), or
        where no route keeps even the least; else the route of the widest it keeps.
        """
        if route.segment_clear(self.obstacles, start, approach, self.clearances[0]):
            return None
        for clearance in self.clearances:
            waypoints = self.router.route(start, approach, clearance)
            if waypoints is not None:
                return np.vstack([start, waypoints])
        return None

    def applied(self, t, u, speed=None):
        """
        Feed the applied speeds (after the safety filter) to the damper and the stuck clock.

        The damper, the rest test and the stuck clock hear the target V; the steering the
        car's ``speed`` (a car that brakes still rolls after V = 0).
        """
        v = u[:, 0]
        self.driven = v if speed is None else speed
        self.fast_at = np.where(np.abs(v) >= self.g.stuck_speed, t, self.fast_at)
        self.last_v = v

    def _readiness(self, phi_d, phi):
        """
        Return nu of (M9) on a path: the speed shrinks while the wheels are far from phi_d.

        nu = max(ready_floor, 1 - |phi_d - phi| / phi_max): at a cusp, or where the path's
        curvature jumps, the car turns its wheels first, then drives, so it leaves the
        cusp on its stretch instead of one wheel-turn's run off it. Used with STAGE along
        planned paths (stage_path reeds_shepp) only.
        """
        lag = np.abs(phi_d - phi) / self.cfg.max_steering
        return np.maximum(self.g.ready_floor, 1.0 - lag)

    def _observe_hold(self, t):
        """
        Take the time since the last sample into the longest recent hold (M9a).

        recent = max(dt, recent exp(-dt / hold_memory)): a late tick on a loaded machine
        makes the step limiter predict over longer holds for about hold_memory seconds.
        """
        dt = self.cfg.period if self.last_t is None else max(0.0, t - self.last_t)
        self.last_t = t
        self.recent_hold = max(dt, self.recent_hold * np.exp(-dt / self.g.hold_memory))

    def _prediction_horizon(self):
        """
        Return the hold the step limiter predicts over (M9a): the longest recent, in [T, H].

        T itself while the holds are T (to rounding: t_k - t_(k-1) differs from T by ulps),
        and always T unless STAGE is along planned paths (the polar STAGE, with or without a
        map; __call__ observes no holds then, and a map that arrives after a late tick must
        not keep its hold): there the longer horizon cost a four-robot team three of 100
        seeds under late ticks (docs/controller.md, "Design choices").
        """
        cfg = self.cfg
        if not self.planned or self.recent_hold <= cfg.period * (1.0 + 1e-6):
            return cfg.period
        return min(self.recent_hold, cfg.hold_horizon)

    def _step_limit(self, q, v, omega, s0, ctx):
        """
        Return the step limiter mu.

        Where S would change sign within the hold the input may act for (the longest
        recent hold, _prediction_horizon), |V| is cut to the crossing (two secant steps,
        neighbours frozen).
        """
        horizon = self._prediction_horizon()

        def s_at(m):
            u = np.column_stack([m * v, omega])
            cfg = self.cfg
            return ctx.speed_function(bicycle_flow(q, u, horizon, cfg.integration_step,
                                                   cfg.wheelbase, cfg.max_steering))
        s1 = s_at(np.ones(len(q)))
        cross = s0 * s1 < 0.0
        if not np.any(cross):
            return np.ones(len(q))
        self.totals['limited_steps'] += cross
        lo, hi, s_lo, s_hi = np.zeros(len(q)), np.ones(len(q)), s0, s1
        m = hi
        for _ in range(2):
            m = np.clip(lo + (hi - lo) * s_lo / np.where(cross, s_lo - s_hi, 1.0), 0.0, 1.0)
            sm = s_at(m)
            keep_lo = sm * s_lo > 0.0
            lo, s_lo = np.where(keep_lo, m, lo), np.where(keep_lo, sm, s_lo)
            hi, s_hi = np.where(keep_lo, hi, m), np.where(keep_lo, s_hi, sm)
        return np.where(cross, m, 1.0)

    def stats(self, rows=slice(None)):
        return {key: int(count[rows].sum()) for key, count in self.totals.items()}
