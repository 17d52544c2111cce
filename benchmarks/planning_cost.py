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
What planning the car paths round a map's obstacles costs at start (math M23).

N robots (the N = 64 row of docs/controller.md: start disc 2.83 m, polygon radius 40 m) on
a map of 1000 x 1000 cells of 10 cm centred on the start, with round pillars and boxes
scattered between 6 and 36 m out (each goal's disc of 2 m kept free). Timed: the map's
distance field, the team's first control step (where every robot plans its path, the
planning grid built once), and each robot's plan alone (median, max), with how many
plans are not the plain shortest car path.

    python benchmarks/planning_cost.py                  # N = 64, 3 first steps; ~1 min
    python benchmarks/planning_cost.py --num-robots 16 --obstacles 300

Figures only, no pass/fail: a recorded run is in docs/benchmarks.md (target: the first
step within 2 s of wall time at N = 64).
"""
import argparse
import time

from formation_control.control.loop import ControlLoop
from formation_control.controllers import docking_path
from formation_control.core import formations, params, reeds_shepp, scenario
from formation_control.core.neighbours import sense
from formation_control.core.occupancy_map import OccupancyMap
import numpy as np

CELLS, RESOLUTION = 1000, 0.1


def obstacle_cells(goals, count, seed):
    """Return the map's cells (H, W): ``count`` pillars and boxes, the goals' discs free."""
    rng = np.random.default_rng(seed)
    half = CELLS * RESOLUTION / 2
    x = -half + (np.arange(CELLS) + 0.5) * RESOLUTION
    gx, gy = np.meshgrid(x, x[::-1])                          # rows from the top
    occupied = np.zeros(gx.shape, dtype=bool)
    for k in range(count):
        r, bearing = rng.uniform(6.0, 36.0), rng.uniform(-np.pi, np.pi)
        cx, cy = r * np.cos(bearing), r * np.sin(bearing)
        if k % 2:
            occupied |= np.hypot(gx - cx, gy - cy) <= rng.uniform(0.25, 0.6)
        else:
            heading = rng.uniform(-np.pi, np.pi)
            u = (gx - cx) * np.cos(heading) + (gy - cy) * np.sin(heading)
            v = -(gx - cx) * np.sin(heading) + (gy - cy) * np.cos(heading)
            half_length, half_width = rng.uniform(0.2, 0.75, 2)
            occupied |= (np.abs(u) <= half_length) & (np.abs(v) <= half_width)
    for px, py, _ in goals:
        occupied &= np.hypot(gx - px, gy - py) > 2.0
    return occupied


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--num-robots', type=int, default=64)
    p.add_argument('--obstacles', type=int, default=200)
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--repeat', type=int, default=3,
                   help='first steps timed, each of a new team (the first with imports)')
    args = p.parse_args()
    n = args.num_robots
    cfg = params.validate({'num_robots': n, 'seed': args.seed, 'init_radius': np.sqrt(n / 8),
                           'formation_radius': max(10.0, 40.0 * n / 64)})
    start, goals = scenario.from_config(cfg), formations.make(cfg)
    half = CELLS * RESOLUTION / 2
    cells = obstacle_cells(goals, args.obstacles, args.seed)
    t0 = time.perf_counter()
    obstacles = OccupancyMap(cells, RESOLUTION, (-half, -half))
    field = time.perf_counter() - t0
    firsts = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        loop = ControlLoop(cfg, start, goals, obstacles=obstacles)
        loop.set_goals(goals)
        made = time.perf_counter() - t0
        t0 = time.perf_counter()
        loop.control(0.0, sense(loop.poses, cfg.sensing_radius, goals))
        firsts.append(time.perf_counter() - t0)
    law = loop.law
    planner = law.stretches.planner
    radius = reeds_shepp.PLAN_FACTOR * cfg.turning_radius
    join = law.gains.join_distance + law.docking.staging_extra
    joins = np.array([docking_path.segments(g, k, s, b)[0, :3] for g, k, s, b in
                      zip(goals, law.docking.k_dock, law.docking.sigma, join)])
    alone, detours = [], 0
    for pose, end in zip(start[:, :3], joins):
        t0 = time.perf_counter()
        path = planner.plan(pose, end)
        alone.append(time.perf_counter() - t0)
        detours += path != reeds_shepp.shortest_path(pose, end, radius)
    print(f'map: {CELLS} x {CELLS} cells of {RESOLUTION:g} m, {int(obstacles.obstacle.sum())} '
          f'obstacle cells, distance field {field:.2f} s; the law and its docking paths '
          f'{made:.2f} s')
    each = ', '.join(f'{t:.2f}' for t in firsts)
    print(f'N = {n}: first control step (every robot plans) {each} s of wall time (median '
          f'{np.median(firsts):.2f} s); a plan '
          f'alone median {1000 * np.median(alone):.0f} ms, max {1000 * max(alone):.0f} ms; '
          f'{detours} of {n} plans round an obstacle (not the plain shortest car path)')


if __name__ == '__main__':
    main()
