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
What the obstacles cost a simulator step: N robots on a 1000 x 1000 cell map, against none.

The team of sim_speed.py (N = 1000: start disc sqrt(N/8), polygon radius 10 N / 8) on a map
of 1000 x 1000 cells of 5 cm centred on the start, with 40 round pillars (radius 0.5 m)
between 14 and 24 m out; the same team without a map, side by side in one run, in
alternating blocks. The first step (where the car paths are planned) is timed apart.

The two runs drive differently (routes, more yields and step-limited robots among the
pillars), so their ratio is not the price of the obstacle term alone: that is measured too,
as the time (cProfile, callees included) inside the code that exists only for obstacles
(the map's lookups, the obstacle barrier, the car paths' planning, route pursuit, the
yield arcs' and DOCK's clearance checks)
over 100 map steps after the blocks.

    python benchmarks/obstacle_cost.py                 # N = 1000; ~2 min on 2 cores
    python benchmarks/obstacle_cost.py --sizes 64 1000 --seconds 10

Figures only, no pass/fail: a recorded run is in docs/benchmarks.md.
"""
import argparse
import cProfile
import pstats
import time

from formation_control.control.loop import ControlLoop
from formation_control.core.neighbours import sense
from formation_control.core.occupancy_map import OccupancyMap
import numpy as np
from sim_speed import team

CELLS, RESOLUTION = 1000, 0.05
# the code that exists only for obstacles: (file name ends with, function name or None: all)
OBSTACLE_CODE = (('core/occupancy_map.py', None), ('core/route.py', None),
                 ('core/car_path.py', None),
                 ('core/potentials.py', 'obstacle_force'),
                 ('core/potentials.py', 'obstacle_barrier'),
                 ('controllers/pose/route_follower.py', None),
                 ('controllers/pose/docking.py', 'clear_ahead'),
                 ('controllers/pose/modes.py', '_arc_clear'),
                 ('controllers/pose/geometry.py', '_with_obstacle_points'))


def pillars(count=40, seed=1):
    """Return the benchmark map's cells (H, W): ``count`` round pillars 14 to 24 m out."""
    rng = np.random.default_rng(seed)
    radius, angle = rng.uniform(14.0, 24.0, count), rng.uniform(0.0, 2 * np.pi, count)
    centres = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    half = CELLS * RESOLUTION / 2
    x = -half + (np.arange(CELLS) + 0.5) * RESOLUTION
    gx, gy = np.meshgrid(x, x[::-1])                          # rows from the top
    near = np.min(np.hypot(gx[..., None] - centres[:, 0], gy[..., None] - centres[:, 1]),
                  axis=-1)
    return near <= 0.5


def steps_per_second(loop, cfg, goals, seconds, first_step):
    """Step ``loop`` for ``seconds`` from sample ``first_step`` on; return (steps/s, next step)."""
    k, t0 = first_step, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        u = loop.control(k * cfg.period, sense(loop.poses, cfg.sensing_radius, goals))
        loop.advance(u)
        k += 1
    return (k - first_step) / (time.perf_counter() - t0), k


def obstacle_share(loop, cfg, goals, first_step, steps):
    """
    Return the obstacle code's share of ``steps`` map steps' time (cProfile, callees in).

    Returns (all of OBSTACLE_CODE, the obstacle barrier's force alone).
    """
    profile = cProfile.Profile()
    profile.enable()
    for k in range(first_step, first_step + steps):
        loop.advance(loop.control(k * cfg.period, sense(loop.poses, cfg.sensing_radius, goals)))
    profile.disable()
    stats = pstats.Stats(profile).stats
    total = sum(own for _, _, own, _, _ in stats.values())

    def entered(code):
        def inside(func):
            path, _, name = func
            return any(path.endswith(f) and what in (None, name) for f, what in code)
        # the time spent inside ``code``, callees (numpy) included, counted where it is
        # entered from the rest of the law
        return sum(cumulative for func, (_, _, _, _, callers) in stats.items() if inside(func)
                   for caller, (_, _, _, cumulative) in callers.items() if not inside(caller))
    return (entered(OBSTACLE_CODE) / total,
            entered([('core/potentials.py', 'obstacle_force')]) / total)


def compare(n, obstacles, seconds, blocks):
    cfg, start, goals = team(n)
    loops = {'no map': ControlLoop(cfg, start, goals),
             'map': ControlLoop(cfg, start, goals, obstacles=obstacles)}
    loops['map'].set_goals(goals)            # with the map's docking paths
    first, next_step = {}, {}
    for name, loop in loops.items():
        t0 = time.perf_counter()
        loop.advance(loop.control(0.0, sense(loop.poses, cfg.sensing_radius, goals)))
        first[name], next_step[name] = time.perf_counter() - t0, 1   # the routes planned
    rates = {name: [] for name in loops}
    for _ in range(blocks):
        for name, loop in loops.items():
            rate, next_step[name] = steps_per_second(loop, cfg, goals, seconds, next_step[name])
            rates[name].append(rate)
    bare, mapped = np.median(rates['no map']), np.median(rates['map'])
    plans = int(loops['map'].law.stretches.plans.sum())
    share, barrier = obstacle_share(loops['map'], cfg, goals, next_step['map'], 100)
    print(f'N = {n:5d}: {bare:6.1f} steps/s without a map, {mapped:6.1f} with it: the map run '
          f'costs {100 * (bare / mapped - 1):5.1f} % more per step; first step '
          f"{first['no map']:.2f} s / {first['map']:.2f} s ({plans} car paths planned)\n"
          f'          the obstacle code: {100 * share:.1f} % of a map step (100 steps profiled, '
          f'callees included): it adds {100 * share / (1 - share):.1f} % to a step\n'
          f'          of which the obstacle barrier (its force): {100 * barrier:.1f} % of a step, '
          f'adding {100 * barrier / (1 - share):.1f} %')


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--sizes', type=int, nargs='+', default=[1000])
    p.add_argument('--seconds', type=float, default=15.0, help='per block')
    p.add_argument('--blocks', type=int, default=3)
    args = p.parse_args()
    cells = pillars()
    half = CELLS * RESOLUTION / 2
    t0 = time.perf_counter()
    obstacles = OccupancyMap(cells, RESOLUTION, (-half, -half))
    print(f'map: {CELLS} x {CELLS} cells of {RESOLUTION:g} m, {int(obstacles.obstacle.sum())} '
          f'obstacle cells, distance field in {time.perf_counter() - t0:.2f} s')
    for n in args.sizes:
        compare(n, obstacles, args.seconds, args.blocks)


if __name__ == '__main__':
    main()
