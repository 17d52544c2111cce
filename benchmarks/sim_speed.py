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
Simulator speed: agent-steps per second, vectorised vs a per-robot loop.

The per-robot Python loop runs the same law, side by side in one run; also the paper
scenario's real-time factor and the peak memory at N = 1000.

    python benchmarks/sim_speed.py                 # N = 8, 64, 512, 1000; ~3 min on 2 cores
    python benchmarks/sim_speed.py --sizes 8 64 --seconds 5
    python benchmarks/sim_speed.py --growth docs/figures/cost_per_agent_step.png   # ~2 min

``--growth FILE``: the vectorised loop's cost per agent-step from N = 8 to N = 10,000
(starts in a disc of radius sqrt(N/8), so the neighbour count per robot stays near the
paper's), each size over its first 100 control steps (``--growth-steps``: the same phase
of the run for every N, the first step's plans included), printed and plotted on log
axes; nothing else is measured.

Figures only, no pass/fail: a recorded run is in docs/benchmarks.md.
"""
import argparse
import math
import resource
import subprocess
import sys
import time

from formation_control.control.loop import ControlLoop
from formation_control.core import formations, params, scenario
from formation_control.core.neighbours import Neighbours, sense
import numpy as np


def team(n, seed=0):
    """
    Return initial poses and goals scaled like the larger teams of docs/controller.md.

    Disc sqrt(N/8), polygon radius growing with N so that neighbouring goals stay ~7.7 m apart.
    """
    cfg = params.validate({'num_robots': n, 'seed': seed, 'init_radius': math.sqrt(n / 8),
                           'formation_radius': max(10.0, 10.0 * n / 8)})
    return cfg, scenario.from_config(cfg), formations.make(cfg)


def vectorised(n, seconds=math.inf, max_steps=math.inf):
    """
    Run the simulator's loop: one vectorised law call and one cKDTree query per step.

    For ``seconds`` of wall time or ``max_steps`` control steps from the start, whichever
    ends first; return agent-steps per second.
    """
    cfg, start, goals = team(n)
    loop = ControlLoop(cfg, start, goals)
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds and steps < max_steps:
        u = loop.control(steps * cfg.period, sense(loop.poses, cfg.sensing_radius, goals))
        loop.advance(u)
        steps += 1
    return steps * n / (time.perf_counter() - t0)


def per_robot(n, seconds):
    """
    Run the baseline: each robot its own law instance, as in an agent node.

    Its neighbours are found by a Python loop over all robots, its dynamics integrated alone.
    """
    cfg, start, goals = team(n)
    robots = [ControlLoop(cfg, start[i:i + 1], ids=[i]) for i in range(n)]
    for i, robot in enumerate(robots):
        robot.set_goals(goals[i:i + 1], goals[:, :2])     # every goal known, as in the node
    r2 = cfg.sensing_radius ** 2
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        poses = [r.poses[0] for r in robots]
        inputs = []
        for i, robot in enumerate(robots):
            heard = [(j, *poses[j], math.inf) for j in range(n)
                     if j != i and (poses[j][0] - poses[i][0]) ** 2
                     + (poses[j][1] - poses[i][1]) ** 2 <= r2]
            nb = Neighbours.empty(1, len(heard))
            for k, (j, x, y, th, s_f) in enumerate(heard):
                nb.pos[0, k], nb.theta[0, k], nb.ids[0, k], nb.mask[0, k] = (x, y), th, j, True
                nb.s_goal[0, k] = 0.5 * np.sum((goals[i, :2] - goals[j, :2]) ** 2)
            inputs.append(robot.control(steps * cfg.period, nb))
        for robot, u in zip(robots, inputs):
            robot.advance(u)
        steps += 1
    return steps * n / (time.perf_counter() - t0)


def paper_real_time_factor():
    from formation_control.sim import simulator
    s = simulator.run(params.validate({}))
    return s['real_time_factor'], s['wall_time_s']


def peak_memory_mb(n, duration):
    """Peak RSS of a child `formation-sim` run with trajectory.csv, without figures."""
    code = ('import resource, tempfile, math\n'
            'from formation_control.core import params\n'
            'from formation_control.sim import simulator\n'
            f"cfg = params.validate({{'num_robots': {n}, 'duration': {duration}, "
            f"'init_radius': math.sqrt({n} / 8), 'formation_radius': 10.0 * {n} / 8}})\n"
            'd = tempfile.mkdtemp(); s = simulator.run(cfg, d, plots=False)\n'
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, s['wall_time_s'])")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), float(out[1])


GROWTH_SIZES = (8, 16, 32, 64, 128, 256, 512, 1000, 2000, 5000, 10000)


def growth(path, steps):
    """
    Print and plot (to ``path``) the cost per agent-step of the vectorised loop vs N.

    Each size over its first ``steps`` control steps, the same stretch of simulated time
    (and so the same phase of the run: every robot plans its path in the first step) for
    every N.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    print(f"{'N':>6} {'us/agent-step':>14}")
    cost = []
    for n in GROWTH_SIZES:
        cost.append(1e6 / vectorised(n, max_steps=steps))
        print(f'{n:>6} {cost[-1]:>14.1f}', flush=True)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(GROWTH_SIZES, cost, 'o-')
    ax.set_xlabel('robots N')
    ax.set_ylabel('cost per agent-step [us]')
    ax.set_title('pose law + sensing + bicycle flow, one vectorised step')
    ax.grid(True, which='both', alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    print(f'N = 10000 vs N = 64: {cost[-1] / cost[GROWTH_SIZES.index(64)]:.2f}x; '
          f'N = 8 vs N = 64: {cost[0] / cost[GROWTH_SIZES.index(64)]:.2f}x; plot: {path}')


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument('--sizes', type=int, nargs='+', default=[8, 64, 512, 1000])
    p.add_argument('--seconds', type=float, default=8.0, help='time per measurement')
    p.add_argument('--memory-duration', type=float, default=60.0)
    p.add_argument('--skip-memory', action='store_true')
    p.add_argument('--growth', metavar='FILE', help='only the cost growth, plotted to FILE')
    p.add_argument('--growth-steps', type=int, default=100,
                   help='control steps per size of --growth (default 100: 2 s at 50 Hz)')
    args = p.parse_args()
    if args.growth:
        return growth(args.growth, args.growth_steps)
    print(f"{'N':>6} {'vectorised':>14} {'per-robot':>12} {'ratio':>7} {'us/agent-step':>14}")
    cost = {}
    for n in args.sizes:
        v = vectorised(n, args.seconds)
        b = per_robot(n, args.seconds)
        cost[n] = 1e6 / v
        print(f'{n:>6} {v:>14,.0f} {b:>12,.0f} {v / b:>7.1f} {cost[n]:>14.1f}', flush=True)
    if 64 in cost and 1000 in cost:
        print(f'cost per agent-step, N = 1000 vs N = 64: {cost[1000] / cost[64]:.2f}x')
    rtf, wall = paper_real_time_factor()
    print(f'paper scenario (N = 8, 60 s at 50 Hz): {wall:.2f} s wall, {rtf:.1f}x real time')
    if not args.skip_memory:
        mb, wall = peak_memory_mb(1000, args.memory_duration)
        print(f'N = 1000, {args.memory_duration:g} s with trajectory.csv: peak RSS {mb:.0f} MB, '
              f'{wall:.0f} s wall')
    print(f'(this process peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f}'
          ' MB)')


if __name__ == '__main__':
    main()
