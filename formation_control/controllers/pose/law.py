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
common barrier beta_ij = h(s)/s^2 (barrier.py). In every mode the speed comes from the speed
lemma (M9), V = sigma c rho mu tanh(g S) with S = dPhi_m/dp . (cos th, sin th) + dPhi_m/dth
tan(phi)/d (mode_potential.py), so V S <= 0 whatever the steering: inside a mode Phi_m
cannot increase and the barrier keeps robots apart. The step limiter mu (step_limit.py), the
chatter damper rho (damper.py) and, on a path, the steering readiness nu only shrink |V|.

Each robot's docking path and staging pose are docking.py's, a sample's geometry
geometry.py's, the gains gains.py's. STAGE drives along the shortest car path
(tracking.py, M18), or with a map (math S4.5) along a route round the obstacles
(route_follower.py, M16), the barrier then with an obstacle term (M15).
"""
import numpy as np

from .barrier import Barrier
from .damper import ChatterDamper
from .docking import Docking
from .gains import for_car
from .geometry import SampleGeometry
from .mode_potential import LinePaths, ModePotential, steering_rate
from .modes import ModeMachine, STAGE
from .route_follower import RouteFollower
from .step_limit import StepLimiter
from .tracking import StretchTracker
from ..base import Law


class PoseController(Law):
    """Design B of math S4.3, vectorised over robots; ``ids`` are the robots' ids."""

    name = 'pose'

    def __init__(self, cfg, n, ids=None, team_size=None):
        super().__init__(cfg, n, ids, team_size)
        self.ids = np.arange(n) if ids is None else np.asarray(ids)
        self.gains = g = for_car(cfg)
        self.braking = cfg.acceleration_limits[1]     # b of (M1c), inf: the car stops at once
        self.docking = Docking(g, n, self.ids, self.team_size, cfg.max_curvature, cfg.bump[:2],
                               cfg.obstacle_bump[1])
        self.modes = ModeMachine(g, n, self.ids, self.docking, self.events)
        self.damper = ChatterDamper(g, n, cfg.period, np.isfinite(self.braking), cfg.bump[1],
                                    cfg.num_robots)
        self.limiter = StepLimiter(n, cfg.period, cfg.hold_horizon, g.hold_memory,
                                   cfg.integration_step, cfg.wheelbase, cfg.max_steering)
        self.barrier = Barrier(cfg.bump, cfg.obstacle_bump, cfg.body, cfg.wheelbase)
        self.stretches = StretchTracker(n, cfg.turning_radius)
        self.driven = np.zeros(n)                 # the car's speed (M1c), for the steering
        self.use_map(None)
        self.reset(np.zeros((n, 4)), np.zeros((n, 3)))

    @property
    def mode(self):
        """Return each robot's mode index (modes.MODES), (N,)."""
        return self.modes.mode

    @property
    def unreachable(self):
        """Return {robot id: why} for the goals the map lets no car dock at."""
        return self.docking.unreachable

    @property
    def stages_on_paths(self):
        """
        Whether STAGE drives along planned paths (stage_path reeds_shepp).

        The steering readiness nu on a path, the creep clock for every robot, the 45-degree
        step-off and the step limiter's recent-hold horizon (M9a) go with it. With a map
        the paths keep clear of its obstacles (M23); with stage_path polar STAGE follows a
        route round them (M16) by the polar law.
        """
        return self.cfg.stage_path == 'reeds_shepp'

    def reset(self, q, goals, known_goals=None, rows=None):
        """
        Take new goals for ``rows`` (default all).

        Each gets its drive direction sigma (forwards if behind the goal line), its docking path
        (clear of the ``known_goals`` of others, default the rows of ``goals``) and STAGE; their
        timers start at the next sample.
        """
        rows = np.ones(len(q), dtype=bool) if rows is None else np.asarray(rows, dtype=bool)
        self.docking.reset(q, goals, known_goals, rows)
        self.modes.reset(rows)
        self.damper.reset(rows)
        self.driven = np.where(rows, 0.0, self.driven)

    def replan(self, goals, known_goals=None):
        """Plan the docking paths, clear of the other known goals; modes are kept."""
        self.docking.replan(goals, known_goals)

    def use_map(self, obstacles):
        """
        Take a (new) map: every STAGE robot routes anew; replan redoes the docking paths.

        A stretch planned before the map came is dropped: it may run through an obstacle.
        The map's obstacles may come later (an agent's map topic).
        """
        self.obstacles = self.docking.obstacles = self.barrier.obstacles = obstacles
        n, clearances = len(self.ids), self.docking.clearances
        self.routes = (None if obstacles is None or self.stages_on_paths else
                       RouteFollower(obstacles, n, clearances, self.gains.route_lookahead))
        self.stretches.use_map(obstacles if self.stages_on_paths else None, self.cfg.body,
                               clearances[-1], clearances[1])
        self.modes.fresh = np.ones(n, dtype=bool)

    def plan(self, i=0):
        return self.docking.describe(i)

    def __call__(self, t, q, goals, nbrs):
        self.modes.timers.begin(t, q)
        if self.stages_on_paths:
            self.limiter.observe(t)
        sample = SampleGeometry(q, goals, nbrs, self.docking, self.ids, self.gains, self.cfg.body)
        stage = self._stage(q, goals, sample)
        yielded = self.modes.switch(t, q, goals, sample, self.stretches.on_last,
                                    np.abs(self.damper.last_v) < self.gains.rest_speed,
                                    self.stages_on_paths)
        if self.obstacles is None:                 # the arc is a way out (controller.md)
            self.damper.release(yielded)
        return self._input(q, self._potential(q, goals, sample, stage), nbrs)

    def _stage(self, q, goals, sample):
        """Return STAGE's (targets, drive directions, routed), moving routes and stretches on."""
        mode, docking = self.modes.mode, self.docking
        staging = mode == STAGE
        if self.routes is not None:
            return self.routes.follow(q, self.modes.take_fresh(), staging, sample.staging,
                                      docking.approach(goals), docking.sigma)
        if self.stages_on_paths:
            self.stretches.follow(q, self.modes.take_fresh(), staging, goals, docking.k_dock,
                                  docking.sigma, self.gains.join_distance + docking.staging_extra)
        return sample.staging, docking.sigma, np.zeros(len(q), dtype=bool)

    def _potential(self, q, goals, sample, stage):
        """Return this sample's ModePotential (after the switches)."""
        modes, docking = self.modes, self.docking
        tracked = self.stretches.tracking & (modes.mode == STAGE)
        paths = LinePaths(goals, docking.k_dock, docking.sigma, tracked, self.stretches)
        return ModePotential(q, sample, modes.mode, stage,
                             (modes.yield_target, modes.yield_sigma), paths, self.barrier,
                             self.gains, self.cfg.max_steering)

    def _input(self, q, potential, nbrs):
        """
        Return the inputs (N, 2): V of the speed lemma, shrunk by rho, nu and mu; omega.

        On a path |V| is also cut to line_step / T (M9c), and for a car that brakes to the
        brake curve (M9b).
        """
        cfg = self.cfg
        s0 = potential.speed_function(q, current=True)
        v = self.damper(potential.speed(cfg.gain_c, s0), q, nbrs)
        # a car that brakes still rolls the other way: steer for the way it rolls (M1c)
        phi_d = potential.steering(np.where(self.driven * v < 0.0, self.driven, v)
                                   if np.isfinite(self.braking) else v)
        omega = steering_rate(phi_d, q[:, 3], cfg.gain_c, self.gains.k_phi, cfg.hold_horizon)
        if self.stages_on_paths:
            v = np.where(potential.line, v * self._readiness(phi_d, q[:, 3]), v)
        v = v * self.limiter(q, v, omega, s0, potential.speed_function, self.stages_on_paths)
        step = self.gains.line_step / self.limiter.period          # (M9c)
        v = np.where(potential.line, np.clip(v, -step, step), v)
        if np.isfinite(self.braking):
            v = self._brake_curve(v, potential)
        return np.column_stack([v, omega])

    def _brake_curve(self, v, potential):
        """
        Cut |V| on a line to sqrt(b d), d the distance to the line's end (M9b).

        The speed from which braking at b / 2 stops at the line's end (a cusp or the goal):
        a car that brakes at b cannot stop where the law's V = 0 would, and overshoots the
        docking tolerance; half of b leaves the lag of one sample's ramp room.
        """
        along = potential.line_frame[0]
        cap = np.sqrt(self.braking * np.abs(along - potential.x_star))
        return np.where(potential.line, np.clip(v, -cap, cap), v)

    def _readiness(self, phi_d, phi):
        """
        Return nu of (M9) on a path: the speed shrinks while the wheels are far from phi_d.

        nu = max(ready_floor, 1 - |phi_d - phi| / phi_max): at a cusp, or where the path's
        curvature jumps, the car turns its wheels first, then drives, so it leaves the
        cusp on its stretch instead of one wheel-turn's run off it. Used with STAGE along
        planned paths (stage_path reeds_shepp) only.
        """
        lag = np.abs(phi_d - phi) / self.cfg.max_steering
        return np.maximum(self.gains.ready_floor, 1.0 - lag)

    def applied(self, t, u, speed=None):
        """
        Feed the applied speeds (after the safety filter) to the damper and the stuck clock.

        The damper, the rest test and the stuck clock hear the target V; the steering the
        car's ``speed`` (a car that brakes still rolls after V = 0).
        """
        v = u[:, 0]
        self.driven = v if speed is None else speed
        self.modes.timers.heard(t, v)
        self.damper.heard(v)

    def stats(self, rows=slice(None)):
        counts = {**self.modes.counts, 'limited_steps': self.limiter.limited,
                  'plans': self.stretches.plans}
        return {key: int(count[rows].sum()) for key, count in counts.items()}
