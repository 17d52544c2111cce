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
from ..core import formations, intruder, occupancy_map, params, scenario
from ..core.metrics import Metrics, within_tolerance
from ..core.neighbours import sense_with_intruders
from ..sim.control_loop import ControlLoop


class Simulation:
    """
    One seeded run of the configured scenario, stepped at the control rate.

    Sample k at ``times[k]``: k T, or with ``hold_jitter`` J > 1 each hold drawn uniformly
    from [T, J T] (a stream of its own, seeded by seed), as a loaded machine's late ticks.
    """

    def __init__(self, cfg):
        self.cfg = cfg
        self.goals = formations.make(cfg)
        self.obstacles = occupancy_map.of_config(cfg)
        self.loop = ControlLoop(cfg, scenario.from_config(cfg), obstacles=self.obstacles)
        unreachable = self.loop.set_goals(self.goals)
        if unreachable:
            robot, why = next(iter(unreachable.items()))
            raise params.ConfigError(f"map file {cfg.map}: robot {robot}'s {why}")
        self.times, self.holds = sample_times(cfg)
        self.steps = len(self.times) - 1
        self.metrics = Metrics(self.goals, self.obstacles, (cfg.turning_radius, cfg.gain_c))
        self.intruder = intruder.Path.of(cfg.intruder) if cfg.intruder else None

    def intruders(self, t):
        """Return the intruders' poses (K, 3) at time t; K = 0 without one."""
        return np.array([self.intruder.pose(t)]) if self.intruder else np.zeros((0, 3))

    def step(self, k):
        """Sample k: sense, compute the input, record, then hold it to the next sample."""
        loop, t = self.loop, self.times[k]
        poses, others = loop.poses, self.intruders(t)
        u = loop.control(t, sense_with_intruders(poses, self.cfg.sensing_radius, self.goals,
                                                 others))
        phi = loop.steering
        self.metrics.update(t, poses, phi, u, others)
        loop.advance(u, self.holds[k])
        return t, poses, phi, u

    def summary(self):
        cfg = self.cfg
        return {**self.metrics.summary(), 'controller': cfg.controller, 'model': cfg.model,
                'seed': cfg.seed, 'num_robots': cfg.num_robots, 'duration': cfg.duration,
                'rate_hz': cfg.rate_hz, 'hold_jitter': cfg.hold_jitter,
                'nonfinite_inputs': self.loop.nonfinite_count,
                'safety_filter': cfg.safety_on, 'safety_cuts': self.loop.safety_cuts,
                'map': cfg.map or None,
                **self.loop.law.stats()}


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
    sim = Simulation(cfg)
    writer = TrajectoryWriter(os.path.join(out_dir, 'trajectory.csv')) if out_dir else None
    history = History(sim.steps + 1)
    start = time.perf_counter()
    try:
        for k in range(sim.steps + 1):
            t, poses, phi, u = sim.step(k)
            history.add(t, poses)
            if writer:
                writer.write(t, poses, phi, u)
            if progress and k % max(1, sim.steps // 10) == 0:
                _progress(t, cfg.duration, sim.metrics)
    finally:
        if writer:
            writer.close()
    summary = sim.summary()
    summary['wall_time_s'] = time.perf_counter() - start
    summary['real_time_factor'] = cfg.duration / max(summary['wall_time_s'], 1e-9)
    if out_dir:
        with open(os.path.join(out_dir, 'summary.json'), 'w', encoding='utf-8') as fh:
            json.dump(summary, fh, indent=2)
        t, poses = history.arrays()
        intruders = (np.array([sim.intruders(tk) for tk in t]) if sim.intruder else None)
        title = f'{cfg.controller}, N = {cfg.num_robots}, seed {cfg.seed}'
        if plots:
            from . import figures  # matplotlib: imported only where figures are drawn
            figures.write_all(out_dir, t, poses, sim.goals, title, sim.obstacles, intruders,
                              cfg.safety_margin)
        if animate:
            from .animation import animate as movie
            movie(out_dir, t, poses, sim.goals, sim.obstacles, intruders, title)
    return summary


def _progress(t, duration, metrics):
    pos, head = metrics.final
    done = int(within_tolerance(pos, head).sum())
    print(f'  t = {t:6.1f} / {duration:g} s   at goal {done}/{len(pos)}   '
          f'min separation {metrics.min_separation:.3f} m', file=sys.stderr, flush=True)
