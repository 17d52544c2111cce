"""The `pose` law: every car reaches its full goal pose, without collision (SPEC S4.3, design B).

A hybrid law: a per-robot mode machine (STAGE, DOCK, BACKUP, YIELD) over one common
barrier beta_ij = h(s)/s^2. In every mode the speed comes from the lemma of S4.3,
V = sigma c rho mu tanh(g S) with S = dPhi_m/dp . (cos th, sin th) + dPhi_m/dth tan(phi)/d,
so V S <= 0 whatever the steering: inside a mode Phi_m cannot increase and the barrier
keeps robots apart. The step limiter mu and the chatter damper rho only shrink |V|.
"""
import numpy as np

from ..chained_form import goal_frame
from ..dynamics import bicycle_flow
from ..potentials import collision_force, wrap_angle
from . import docking_path, polar
from .base import Law

STAGE, DOCK, BACKUP, YIELD = 0, 1, 2, 3
MODES = ("STAGE", "DOCK", "BACKUP", "YIELD")

STAGING_DISTANCE = 3.0      # m behind the goal on its heading line
PUSH_BACK, MAX_PUSH_BACKS, NO_PROGRESS_S, STAGING_NEAR = 2.0, 3, 4.0, 1.5
LAM_DOCK = 0.5              # line potential lam_d (x~ - x*)^2 / 2
BACKUP_DISTANCE, MAX_BACKUPS = 1.5, 6
BACKUP_MAX_OFFSET, BACKUP_MAX_TURN = 0.15, np.radians(10.0)   # m, rad: a cusp's BACKUP
KAPPA_MAX = 0.58            # 1/m, docking curvature limit
LANE_SHIFT = 1.5            # m per unit right-hand weight: passing a neighbour ahead in DOCK
G_POLAR, G_LINE = 1.0, 10.0
REST_SPEED = 0.01           # m/s
ALONG_TOL, POSITION_TOL, HEADING_TOL = 0.02, 0.006, np.radians(0.6)
STUCK_SPEED, STUCK_S, STUCK_ALONE_S, STUCK_MIN_DISTANCE, NEAR = 0.1, 1.0, 3.0, 0.3, 1.5
YIELD_CHORD, YIELD_CHORD_ANGLE, YIELD_TURN = 3.0, np.radians(-35.0), np.radians(-70.0)
YIELD_MIN_S, YIELD_MAX_S = 2.0, 8.0
MAX_SWITCHES = 30
K_PHI = 4.0
RHO_GROWTH, RHO_SAMPLE = 1.05, 0.02   # the chatter damper's recovery: x1.05 per 20 ms
# per-robot state a reset starts afresh, with its initial value
FRESH = {"mode": STAGE, "switches": 0, "staging_extra": 0.0, "push_backs": 0, "backups": 0,
         "rho": 1.0, "last_v": 0.0, "yield_sigma": 1.0}
# per-robot timers started at a robot's first sample after a reset (None: that sample's t)
CLOCKS = {"t_mode": None, "fast_at": None,  # fast_at: the last time |V| >= STUCK_SPEED
          "lower_at": -np.inf,               # the last time a lower-id robot was within R
          "best_stage": np.inf, "best_at": None}


class PoseController(Law):
    """Design B of SPEC S4.3, vectorised over robots; ``ids`` are the robots' ids."""

    name = "pose"

    def __init__(self, cfg, n, ids=None):
        super().__init__(cfg, n, ids)
        self.ids = np.arange(n) if ids is None else np.asarray(ids)
        # T c k_phi < 1: the held steering update cannot overshoot phi_d (|phi| < phi_max)
        self.k_phi = min(K_PHI, 0.8 / (cfg.period * cfg.gain_c))
        # rho recovers by RHO_GROWTH per RHO_SAMPLE of time, whatever the rate
        self.rho_growth = RHO_GROWTH ** (cfg.period / RHO_SAMPLE)
        self.totals = {"mode_switches": 0, "yields": 0, "backups": 0, "push_backs": 0,
                       "limited_steps": 0}
        for name, value in FRESH.items():
            setattr(self, name, np.full(n, value))
        self.sigma = np.ones(n)
        self.yield_target = np.zeros((n, 3))
        for name in CLOCKS:
            setattr(self, name, np.zeros(n))
        self.unclocked = np.ones(n, dtype=bool)
        self.reset(np.zeros((n, 4)), np.zeros((n, 3)))

    def reset(self, q, goals, known_goals=None, rows=None):
        """New goals for ``rows`` (default all): drive direction sigma (forwards if behind
        the goal line), the docking paths (clear of the ``known_goals`` of others, default
        the rows of ``goals``), STAGE; their timers start at the next sample."""
        rows = np.ones(len(q), dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
        along = goal_frame(q, goals)[0]
        self.sigma = np.where(rows, np.where(along < 0.0, 1.0, -1.0), self.sigma)
        self.replan(goals, known_goals)
        for name, value in FRESH.items():
            setattr(self, name, np.where(rows, value, getattr(self, name)))
        self.yield_target = np.where(rows[:, None], 0.0, self.yield_target)
        self.unclocked = self.unclocked | rows

    def replan(self, goals, known_goals=None):
        """The docking paths, clear of the other known goals; modes are kept."""
        # bent paths use at most half the steering limit: the rest is for tracking
        k_max = 0.5 * np.tan(self.cfg.max_steering) / self.cfg.wheelbase
        self.k_dock = docking_path.choose_curvature(goals, self.sigma, known_goals, k_max)

    def plan(self, i=0):
        k = self.k_dock[i]
        drive = "forwards" if self.sigma[i] > 0 else "in reverse"
        if k == 0.0:
            return f"docking {drive} along the goal's heading line"
        return (f"docking {drive} along an arc, k = {k:+.2f} 1/m: another goal lies within "
                f"{docking_path.CLEARANCE:g} m of the heading line")

    def _start_clocks(self, t):
        """The timers of the robots reset since the last sample start now."""
        rows = self.unclocked
        for name, value in CLOCKS.items():
            setattr(self, name, np.where(rows, t if value is None else value,
                                         getattr(self, name)))
        self.unclocked = np.zeros_like(rows)

    # -- the law -------------------------------------------------------------------------
    def __call__(self, t, q, goals, nbrs):
        if np.any(self.unclocked):
            self._start_clocks(t)
        ctx = _Context(self, q, goals, nbrs)
        self._transitions(t, q, goals, nbrs, ctx)
        ctx.targets(self)
        s0 = ctx.speed_function(q, current=True)
        base = -self.cfg.gain_c * ctx.sign * np.tanh(ctx.gain * s0)
        alternate = base * self.last_v < 0.0
        self.rho = np.where(alternate, 0.5 * self.rho,
                            np.minimum(1.0, self.rho_growth * self.rho))
        v = self.rho * base
        omega = self.cfg.gain_c * np.tanh(self.k_phi * (ctx.steering(v) - q[:, 3]))
        v = v * self._step_limit(q, v, omega, s0, ctx)
        self.fast_at = np.where(np.abs(v) >= STUCK_SPEED, t, self.fast_at)
        self.last_v = v
        return np.column_stack([v, omega])

    def _step_limit(self, q, v, omega, s0, ctx):
        """mu: where S would change sign within one hold interval, cut |V| to the crossing
        (two secant steps, neighbours frozen)."""
        def s_at(m):
            u = np.column_stack([m * v, omega])
            cfg = self.cfg
            return ctx.speed_function(bicycle_flow(q, u, cfg.period, cfg.integration_step,
                                                   cfg.wheelbase, cfg.max_steering))
        s1 = s_at(np.ones(len(q)))
        cross = s0 * s1 < 0.0
        if not np.any(cross):
            return np.ones(len(q))
        self.totals["limited_steps"] += int(cross.sum())
        lo, hi, s_lo, s_hi = np.zeros(len(q)), np.ones(len(q)), s0, s1
        m = hi
        for _ in range(2):
            m = np.clip(lo + (hi - lo) * s_lo / np.where(cross, s_lo - s_hi, 1.0), 0.0, 1.0)
            sm = s_at(m)
            keep_lo = sm * s_lo > 0.0
            lo, s_lo = np.where(keep_lo, m, lo), np.where(keep_lo, sm, s_lo)
            hi, s_hi = np.where(keep_lo, hi, m), np.where(keep_lo, s_hi, sm)
        return np.where(cross, m, 1.0)

    # -- the mode machine ----------------------------------------------------------------
    def _transitions(self, t, q, goals, nbrs, ctx):
        mode, free = self.mode, self.switches < MAX_SWITCHES
        at_rest = np.abs(self.last_v) < REST_SPEED
        xi = self.sigma * ctx.s
        self.lower_at = np.where(ctx.lower_in_range, t, self.lower_at)
        # STAGE -> DOCK inside the funnel behind the goal
        funnel = ((-(6.0 + 2.0 * self.staging_extra) < xi) & (xi < -0.5)
                  & (np.abs(ctx.y) < 0.12 * np.abs(xi))
                  & (np.abs(ctx.dth_path) < np.minimum(np.radians(20.0),
                                                       np.radians(7.0) * np.abs(xi))))
        self._enter((mode == STAGE) & funnel & free, DOCK, t)
        self._push_back(t, ctx)
        # DOCK: a cusp when at rest on the goal but not yet within tolerance; off the line
        on_goal = (ctx.e_goal < POSITION_TOL) & (np.abs(ctx.dth) < HEADING_TOL)
        cusp = (self.mode == DOCK) & at_rest & (np.abs(ctx.s) < ALONG_TOL) & ~on_goal & free
        self.backups += cusp
        self.totals["backups"] += int(cusp.sum())
        # a 1.5 m backup corrects only a small offset: a larger one is staged again
        small = (np.abs(ctx.y) <= BACKUP_MAX_OFFSET) & (np.abs(ctx.dth_path) <= BACKUP_MAX_TURN)
        again = cusp & small & (self.backups <= MAX_BACKUPS)
        self._enter(again, BACKUP, t)
        self._enter(cusp & ~again, STAGE, t)
        off_line = (np.abs(ctx.y) > np.maximum(1.0, 0.3 * np.abs(xi))) | \
            (np.abs(ctx.dth_path) > np.radians(60.0))
        # pushed aside while passing a neighbour is expected: the line is kept meanwhile
        self._enter((self.mode == DOCK) & off_line & ~ctx.sensed & free, STAGE, t)
        # BACKUP -> DOCK at the backup point, or stopped there
        x_back = -self.sigma * BACKUP_DISTANCE
        back_done = (np.abs(ctx.s - x_back) < 0.05) | (at_rest & (t - self.t_mode > 0.5))
        self._enter((self.mode == BACKUP) & back_done & free, DOCK, t)
        # YIELD: the deadlock tie-break
        in_yield = t - self.t_mode
        leave = (self.mode == YIELD) & (((in_yield >= YIELD_MIN_S) & ~ctx.lower_in_range)
                                        | (in_yield >= YIELD_MAX_S))
        self._enter(leave & free, STAGE, t)
        slow = t - self.fast_at
        stuck = ((self.mode != YIELD) & (slow > STUCK_S) & ctx.near
                 & (ctx.distance_to_target(self) > STUCK_MIN_DISTANCE))
        give_way = stuck & (ctx.lower_near | (slow > STUCK_ALONE_S)) & free
        if np.any(give_way):
            self._yield(give_way, q, nbrs, t)

    def _enter(self, mask, mode, t):
        if not np.any(mask):
            return
        for i in np.flatnonzero(mask):
            self.events.append((t, int(self.ids[i]), MODES[self.mode[i]], MODES[mode]))
        self.mode = np.where(mask, mode, self.mode)
        self.t_mode = np.where(mask, t, self.t_mode)
        self.switches += mask
        self.totals["mode_switches"] += int(mask.sum())
        if mode == STAGE:
            self.backups = np.where(mask, 0, self.backups)
            self.best_stage = np.where(mask, np.inf, self.best_stage)
            self.best_at = np.where(mask, t, self.best_at)

    def _push_back(self, t, ctx):
        """No progress for 4 s near the staging pose, no neighbour near: stage 2 m further back."""
        staging = self.mode == STAGE
        better = staging & (ctx.e_stage < self.best_stage - 0.05)
        self.best_stage = np.where(better, ctx.e_stage, self.best_stage)
        self.best_at = np.where(better, t, self.best_at)
        push = (staging & (t - self.best_at > NO_PROGRESS_S) & (ctx.e_stage < STAGING_NEAR)
                & ~ctx.near & (self.push_backs < MAX_PUSH_BACKS))
        if np.any(push):
            self.staging_extra += PUSH_BACK * push
            self.push_backs += push
            self.best_stage = np.where(push, np.inf, self.best_stage)
            self.best_at = np.where(push, t, self.best_at)
            self.totals["push_backs"] += int(push.sum())

    def _yield(self, mask, q, nbrs, t):
        """Target: the end of a circular arc to the right of the free direction (away from the
        close neighbours): chord 3 m at -35 deg, heading change -70 deg, driven forwards or in
        reverse, whichever starts closer to the free direction."""
        d = nbrs.pos - q[:, None, :2]
        dist = np.hypot(d[..., 0], d[..., 1])
        close = nbrs.mask & (dist < NEAR)
        unit = np.where(close[..., None], d / np.maximum(dist, 1e-9)[..., None], 0.0)
        away = -np.sum(unit, axis=1)
        free_dir = np.arctan2(away[:, 1], away[:, 0])
        sig = np.where(np.cos(free_dir - q[:, 2]) >= 0.0, 1.0, -1.0)
        flip = np.where(sig < 0, np.pi, 0.0)
        chord = free_dir + YIELD_CHORD_ANGLE
        target = np.column_stack([q[:, 0] + YIELD_CHORD * np.cos(chord),
                                  q[:, 1] + YIELD_CHORD * np.sin(chord),
                                  wrap_angle(free_dir + YIELD_TURN - flip)])
        self.yield_target = np.where(mask[:, None], target, self.yield_target)
        self.yield_sigma = np.where(mask, sig, self.yield_sigma)
        self.totals["yields"] += int(mask.sum())
        self._enter(mask, YIELD, t)

    def stats(self):
        return dict(self.totals)


class _Context:
    """One sample's geometry: the docking path frame, the neighbours, the mode targets."""

    def __init__(self, law, q, goals, nbrs):
        cfg = law.cfg
        self.cfg, self.goals, self.nbrs, self._q = cfg, goals, nbrs, q
        self.k_dock, self.sigma = law.k_dock, law.sigma
        self.s, self.y, self.dth_path, self.k_path = docking_path.frame(q, goals, self.k_dock,
                                                                        self.sigma)
        self.dth = wrap_angle(q[:, 2] - goals[:, 2])
        self.e_goal = np.hypot(q[:, 0] - goals[:, 0], q[:, 1] - goals[:, 1])
        staging = STAGING_DISTANCE + law.staging_extra
        self.staging = docking_path.point(goals, self.k_dock, self.sigma, -self.sigma * staging)
        self.e_stage = np.hypot(*(self.staging[:, :2] - q[:, :2]).T)
        dist = np.where(nbrs.mask, np.hypot(*(nbrs.pos - q[:, None, :2]).transpose(2, 0, 1)),
                        np.inf)
        lower = nbrs.ids < law.ids[:, None]
        self.near = np.any(dist < NEAR, axis=1)
        self.lower_near = np.any((dist < NEAR) & lower, axis=1)
        self.lower_in_range = np.any(nbrs.mask & lower, axis=1)
        self.sensed = np.any(nbrs.mask, axis=1)

    def distance_to_target(self, law):
        mode = law.mode
        return np.where(mode == STAGE, self.e_stage, np.where(
            mode == DOCK, self.e_goal, np.where(
                mode == BACKUP, np.abs(self.s + law.sigma * BACKUP_DISTANCE), np.inf)))

    def targets(self, law):
        """The mode's target: a pose for the polar law (STAGE, YIELD), a line point for
        DOCK (x* = 0) and BACKUP (x* = -sigma 1.5 m)."""
        mode = law.mode
        self.line = (mode == DOCK) | (mode == BACKUP)
        self.polar_target = np.where((mode == YIELD)[:, None], law.yield_target, self.staging)
        self.polar_sigma = np.where(mode == YIELD, law.yield_sigma, law.sigma)
        self.x_star = np.where(mode == BACKUP, -law.sigma * BACKUP_DISTANCE, 0.0)
        self.gain = np.where(self.line, G_LINE, G_POLAR)
        self.sign = np.where(self.line, 1.0, self.polar_sigma)
        self.geometry = (None if self.line.all()      # only the polar modes need it
                         else polar.polar(self._q, self.polar_target, self.polar_sigma))

    def speed_function(self, q, current=False):
        """S of each robot's mode potential plus the common barrier, in its driving frame;
        ``current``: ``q`` is this sample's state (its geometry is known)."""
        force = collision_force(q[:, :2], self.nbrs, self.cfg.bump, s_goal=np.inf)

        def on_polar():
            g = self.geometry if current else polar.polar(q, self.polar_target,
                                                          self.polar_sigma)
            return polar.speed_function(g, force, self.cfg.wheelbase)

        def on_line():
            along, lateral, dth, k = ((self.s, self.y, self.dth_path, self.k_path) if current
                                      else docking_path.frame(q, self.goals, self.k_dock,
                                                              self.sigma))
            # d/dt of lam_d (s - x*)^2 / 2 per unit speed: s' = cos(dth) / (1 - k y) (Frenet);
            # exact wherever DOCK runs (|y| < 1 m, |k| <= 0.3 1/m: 1 - k y >= 0.7)
            return (LAM_DOCK * (along - self.x_star) * np.cos(dth)
                    / np.maximum(1.0 - k * lateral, 0.1)
                    + force[:, 0] * np.cos(q[:, 2]) + force[:, 1] * np.sin(q[:, 2]))

        return _lazy(self.line, on_line, on_polar)

    def steering(self, v):
        """phi_d = phi_max tanh(atan(d kappa) / phi_max) with the mode's curvature (S4.3)."""
        cfg = self.cfg
        motion = np.where(v != 0.0, np.sign(v), 1.0)

        def on_polar():
            return self.polar_sigma * polar.curvature(self.geometry, v * self.polar_sigma,
                                                      self._q[:, :2], self.nbrs)

        def on_line():
            look = 0.25 + 0.2 * np.abs(v)
            heading_m = self._q[:, 2] + np.where(motion < 0, np.pi, 0.0)
            # keep right of neighbours ahead on the line: track a line shifted to the right
            y_m = motion * self.y + LANE_SHIFT * polar.right_hand(self._q[:, :2], heading_m,
                                                                    self.nbrs)
            kappa_m = -KAPPA_MAX * np.tanh(
                (y_m / look ** 2 + 2.0 * np.sin(self.dth_path) / look) / KAPPA_MAX)
            return self.k_path + motion * kappa_m

        kappa = _lazy(self.line, on_line, on_polar)
        # a soft limit centred on the path's own steering angle phi_0 (0 off an arc), so that
        # the arc is tracked without bias: phi_d = phi_0 + w tanh((atan(d kappa) - phi_0) / w)
        phi_0 = np.where(self.line, np.arctan(cfg.wheelbase * self.k_path), 0.0)
        width = cfg.max_steering - np.abs(phi_0)
        return phi_0 + width * np.tanh((np.arctan(cfg.wheelbase * kappa) - phi_0) / width)


def _lazy(mask, when_true, when_false):
    """np.where(mask, when_true(), when_false()), calling only the branches some robot needs."""
    if mask.all():
        return when_true()
    if not mask.any():
        return when_false()
    return np.where(mask, when_true(), when_false())
