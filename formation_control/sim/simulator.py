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

"""In-process simulator of N robots: the same sampled-data loop and laws as the agent nodes."""
import json
import os
import sys
import time

import numpy as np

from .recording import History, TrajectoryWriter
from ..control.loop import ControlLoop, refuse_unreachable
from ..core import formation_path, formations, intruder, occupancy_map, params, scenario
from ..core.metrics import Metrics, SlotErrors, within_tolerance
from ..core.neighbours import sense


class Simulation:
    """
    Seeded runs of the configured scenario, stepped together at the control rate.

    One run (``seeds`` None: cfg.seed), or a batch: one team per seed, every team's robots
    in one vectorised loop (law, safety filter, plant), each team sensing only its own
    robots, so that each team drives the run its seed alone gives, bit for bit
    (test_simulator.py), at a fraction of the cost per run. Team b's robots are the rows
    ``rows[b]``. Sample k at ``times[k]``: k T, or with ``hold_jitter`` J > 1 each hold
    drawn uniformly from [T, J T] (a stream of its own, seeded by seed), as a loaded
    machine's late ticks; a batch needs the same times for every seed, so no jitter.
    """

    def __init__(self, cfg, seeds=None):
        self.cfgs = [cfg] if seeds is None else [params.validate({'seed': s}, cfg) for s in seeds]
        if len(self.cfgs) > 1 and cfg.hold_jitter != 1.0:
            raise params.ConfigError('a batch of seeded runs needs hold_jitter 1 (each seed '
                                     f'draws its own sample times), not {cfg.hold_jitter:g}')
        self.cfg, team = cfg, cfg.num_robots
        self.rows = [slice(b * team, (b + 1) * team) for b in range(len(self.cfgs))]
        self.goals = np.vstack([formations.make(c) for c in self.cfgs])
        self.obstacles = occupancy_map.of_config(cfg)
        starts = np.vstack([scenario.from_config(c) for c in self.cfgs])
        self.loop = ControlLoop(cfg, starts, ids=np.tile(np.arange(team), len(self.cfgs)),
                                obstacles=self.obstacles, team_size=team)
        self.path = formation_path.of_config(cfg, formations.make(cfg))
        if self.path is None:
            refuse_unreachable(cfg, self.loop.set_goals(self.goals))
        else:                                   # the goals: the slots where the path ends
            path, offsets = self.path
            self.path = (path, np.tile(offsets, (len(self.cfgs), 1)))
            refuse_unreachable(cfg, self.loop.set_path(*self.path))
            self.goals, self.slot_errors = self.loop.goals.copy(), SlotErrors(team)
        self.times, self.holds = sample_times(cfg)
        self.steps = len(self.times) - 1
        # the shortest car path to the goal bounds a drive to a fixed goal only
        car = (cfg.turning_radius, cfg.gain_c) if self.path is None else None
        self.metrics = Metrics(self.goals, self.obstacles, car, team, cfg.body,
                               cfg.collision_distance)
        self.intruder = intruder.Path.of(cfg.intruder) if cfg.intruder else None

    def settled(self, t):
        """Whether every team has held its goals for settle_time by t (never with 0)."""
        wait = self.cfg.settle_time
        return wait > 0.0 and self.metrics.settled(t, wait)

    def intruders(self, t):
        """Return the intruders' poses (K, 3) at time t; K = 0 without one."""
        return np.array([self.intruder.pose(t)]) if self.intruder else np.zeros((0, 3))

    def step(self, k):
        """
        Sample k: sense, compute the input, record, then hold it to the next sample.

        Return t, the poses, the steering and (v, omega): v the input V, or with acceleration
        limits the speed the car drives at at t (its input is a target, M1c).
        """
        loop, t, cfg = self.loop, self.times[k], self.cfg
        poses, others = loop.poses, self.intruders(t)
        speeds = loop.model.speed(loop.state) if loop.model.inertia else None
        u = loop.control(t, sense(poses, cfg.sensing_radius, self.goals, others,
                                  cfg.num_robots, speeds))
        phi = loop.steering
        self.metrics.update(t, poses, phi, u, others)
        if loop.slots is not None:                 # a moving formation, under way
            self.slot_errors.observe(t, poses, loop.slots)
        loop.advance(u, self.holds[k])
        return t, poses, phi, (u if speeds is None else np.column_stack([speeds, u[:, 1]]))

    def summary(self, b=0):
        """Return team b's summary: the measures, the settings, the law's counts."""
        cfg, rows, loop = self.cfgs[b], self.rows[b], self.loop
        return {**self.metrics.summary(b), 'controller': cfg.controller, 'model': cfg.model,
                'seed': cfg.seed, 'num_robots': cfg.num_robots, 'duration': cfg.duration,
                'rate_hz': cfg.rate_hz, 'hold_jitter': cfg.hold_jitter,
                'nonfinite_inputs': int(loop.nonfinite_count[rows].sum()),
                'safety_filter': cfg.safety_on, 'safety_cuts': loop.safety_cuts(rows),
                'map': cfg.map or None, 'batch': len(self.cfgs),
                **loop.law.stats(rows),
                **({} if self.path is None else
                   {'formation_error': self.slot_errors.summary(b)})}


def sample_times(cfg):
    """
    Return the sample times t_0..t_K [s], 0 to the duration, and the holds after each.

    t_k = k T without jitter (K = duration / T, every hold T); else the holds are drawn
    uniformly from [T, hold_jitter T] and the last sample is at the duration.
    """
    steps = round(cfg.duration * cfg.rate_hz)
    if cfg.hold_jitter == 1.0:
        return [k * cfg.period for k in range(steps + 1)], [cfg.period] * (steps + 1)
    rng = np.random.default_rng([cfg.seed, 1])       # not the stream of the initial poses
    holds = rng.uniform(cfg.period, cfg.hold_jitter * cfg.period, steps + 1)
    times = np.concatenate([[0.0], np.cumsum(holds)])
    times = [float(t) for t in times[times < cfg.duration]] + [cfg.duration]
    return times, list(np.diff(times)) + [cfg.period]


def run(cfg, out_dir=None, progress=False, plots=True, animate=False):
    """
    Run to ``cfg.duration``; with ``out_dir`` write trajectory.csv, summary.json, figures.

    ``animate``: also an animation of the run (run.mp4 or run.gif, animation.py).
    """
    return run_seeds(cfg, None, [out_dir], progress, plots, animate)[0]


def run_seeds(cfg, seeds, out_dirs, progress=False, plots=True, animate=False):
    """
    Run the ``seeds`` (None: cfg.seed alone) as one batch (Simulation); return the summaries.

    The batch ends at the duration, or (settle_time > 0) once every team has held its goals
    that long (``end``: 'converged', else 'duration'; ``t_end`` the last sample's time).
    Each run's records go to its folder of ``out_dirs`` (one per run; None: no records), as
    run writes them; wall_time_s is the batch's.
    """
    sim = Simulation(cfg, seeds)
    writers = [TrajectoryWriter(os.path.join(d, 'trajectory.csv')) if d else None
               for d in out_dirs]
    histories = [History(sim.steps + 1) for _ in out_dirs]
    start, end = time.perf_counter(), 'duration'
    try:
        for k in range(sim.steps + 1):
            t, poses, phi, u = sim.step(k)
            for rows, history, writer in zip(sim.rows, histories, writers):
                history.add(t, poses[rows])
                if writer:
                    writer.write(t, poses[rows], phi[rows], u[rows])
            if progress and k % max(1, sim.steps // 10) == 0:
                _progress(t, cfg.duration, sim.metrics)
            if sim.settled(t):
                end = 'converged'
                break
    finally:
        for writer in writers:
            if writer:
                writer.close()
    wall = time.perf_counter() - start
    summaries = []
    for b, (out_dir, history) in enumerate(zip(out_dirs, histories)):
        summary = {**sim.summary(b), 'end': end, 't_end': t, 'wall_time_s': wall,
                   'real_time_factor': t / max(wall, 1e-9)}
        if out_dir:
            _write_records(sim, b, out_dir, summary, history, plots, animate)
        summaries.append(summary)
    return summaries


def _write_records(sim, b, out_dir, summary, history, plots, animate):
    """Write run b's summary.json and, if asked, its figures and animation."""
    with open(os.path.join(out_dir, 'summary.json'), 'w', encoding='utf-8') as fh:
        json.dump(summary, fh, indent=2)
    t, poses = history.arrays()
    intruders = (np.array([sim.intruders(tk) for tk in t]) if sim.intruder else None)
    cfg, goals = sim.cfgs[b], sim.goals[sim.rows[b]]
    title = f'{cfg.controller}, N = {cfg.num_robots}, seed {cfg.seed}'
    if not (plots or animate):
        return
    from . import figures  # matplotlib: imported only where figures are drawn
    trace = (None if sim.path is None else figures.SlotTrace.of(
        sim.path[0], sim.path[1][sim.rows[b]], t, sim.slot_errors.errors(b),
        summary['formation_error']))
    if plots:
        figures.write_all(out_dir, t, poses, goals, title, sim.obstacles, intruders,
                          cfg.safety_margin, cfg.body, trace)
    if animate:
        from .animation import animate as movie
        movie(out_dir, t, poses, goals, sim.obstacles, intruders, title, cfg.body, trace)


def _progress(t, duration, metrics):
    """Print the first run's progress: robots at their goals, least separation so far."""
    pos, head = (e[:metrics.team_size] for e in metrics.final)
    done = int(within_tolerance(pos, head).sum())
    print(f'  t = {t:6.1f} / {duration:g} s   at goal {done}/{len(pos)}   '
          f'min separation {metrics.min_separation[0]:.3f} m', file=sys.stderr, flush=True)
