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
A map suite no one tuned on: seeded nav2 maps of four families, and a sweep over them.

    python3 benchmarks/maps.py --first-map 25 --maps 25 --seeds 0:4  # the whole suite
    python3 benchmarks/maps.py --families pillars --maps 3 --seeds 0:2 --density 1.5

Families (each map 28 m x 28 m at 5 cm round the paper's scenario; no family draws within
START_FREE of the centre, where the robots start, and every goal's surroundings are kept
free):

- pillars: round pillars of radius 0.25-0.6 m scattered between the start disc and the
  goals (12 x density of them);
- doorways: square walls round the start disc, half-sizes 4.5 m and 7.5 m, each with
  2-4 doorways of 2.0-2.5 m (density: each second wall and one doorway less per unit);
- corridors: radial walls (spokes) from 3 m to 8.5 m out at random bearings, making
  corridors between them (4 x density spokes);
- clutter: boxes of 0.4-1.5 m at random headings and pillars (8 x density of each).

A map is kept only if the project accepts it as a user's map (formation-sim refuses a goal
the map leaves no room to dock at) and every goal is reachable from its robot's start
keeping the routes' least clearance; else it is drawn again from the same seeded stream.
Each map is written as YAML + PGM under OUT/maps/; each run of seeds x maps goes through
formation-sim's batch (OUT/<family>/<map>/seed_K), and one tally line per family is printed:
runs converged, with collision, with an obstacle contact, t_conv median (against the
no-map median of the same seeds), path efficiency mean (driven / shortest car path with
the obstacles ignored: a lower bound), and beside it what the maps ask for: the mean of the
law's planned clear car paths (M23) from each start to its goal over that bound. The law
is tuned on maps from index 100 on (``--first-map 100``); map 0 of each family was looked
at while the planner was built, so docs/controller.md's figure is maps 25 to 49
(``--first-map 25``), which no one looked at before.
"""
import argparse
import os
import sys
import zlib

from formation_control.control.loop import ControlLoop, refuse_unreachable
from formation_control.core import (car_path, formations, occupancy_map, params,
                                    reeds_shepp, scenario)
from formation_control.core.route import Router
from formation_control.sim import cli
import numpy as np
from PIL import Image
import yaml

FAMILIES = ('pillars', 'doorways', 'corridors', 'clutter')
SIZE, RESOLUTION = 28.0, 0.05          # m: the square map's side, its cell
START_FREE = 2.5                       # m: no family draws this near the centre (the starts)
GOAL_FREE = 2.0                        # m: each goal's disc kept free
ATTEMPTS = 50                          # draws of one map before it is given up


def grid():
    """Return the cell centres' x, y (H, W), row 0 at the top (nav2's image order)."""
    n = int(round(SIZE / RESOLUTION))
    centres = -SIZE / 2 + (np.arange(n) + 0.5) * RESOLUTION
    x, y = np.meshgrid(centres, centres[::-1])
    return x, y


def disc(x, y, cx, cy, r):
    return np.hypot(x - cx, y - cy) <= r


def segment(x, y, a, b, half_width):
    """Cells within ``half_width`` of the segment a-b (2,) each."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ab = b - a
    t = np.clip(((x - a[0]) * ab[0] + (y - a[1]) * ab[1]) / max(ab @ ab, 1e-12), 0.0, 1.0)
    return np.hypot(x - a[0] - t * ab[0], y - a[1] - t * ab[1]) <= half_width


def box(x, y, cx, cy, length, width, heading):
    c, s = np.cos(heading), np.sin(heading)
    u, v = (x - cx) * c + (y - cy) * s, -(x - cx) * s + (y - cy) * c
    return (np.abs(u) <= length / 2) & (np.abs(v) <= width / 2)


def annulus_point(rng, inner, outer):
    r, bearing = rng.uniform(inner, outer), rng.uniform(-np.pi, np.pi)
    return r * np.cos(bearing), r * np.sin(bearing)


def pillars(x, y, rng, density):
    occupied = np.zeros(x.shape, dtype=bool)
    for _ in range(int(round(12 * density))):
        occupied |= disc(x, y, *annulus_point(rng, 3.0, 12.0), rng.uniform(0.25, 0.6))
    return occupied


def doorways(x, y, rng, density):
    occupied = np.zeros(x.shape, dtype=bool)
    for half in (4.5, 7.5)[:max(1, min(2, int(round(2 * density))))]:
        corners = [(-half, -half), (half, -half), (half, half), (-half, half)]
        wall = np.zeros(x.shape, dtype=bool)
        for k in range(4):
            wall |= segment(x, y, corners[k], corners[(k + 1) % 4], 0.1)
        for _ in range(max(2, 5 - int(round(density)))):      # the doorways
            bearing, width = rng.uniform(-np.pi, np.pi), rng.uniform(2.0, 2.5)
            scale = half / max(abs(np.cos(bearing)), abs(np.sin(bearing)))
            wall &= ~disc(x, y, scale * np.cos(bearing), scale * np.sin(bearing), width / 2)
        occupied |= wall
    return occupied


def corridors(x, y, rng, density):
    occupied = np.zeros(x.shape, dtype=bool)
    for _ in range(int(round(4 * density))):
        bearing = rng.uniform(-np.pi, np.pi)
        direction = np.array([np.cos(bearing), np.sin(bearing)])
        occupied |= segment(x, y, 3.0 * direction, 8.5 * direction, 0.1)
    return occupied


def clutter(x, y, rng, density):
    occupied = pillars(x, y, rng, 8 * density / 12)
    for _ in range(int(round(8 * density))):
        occupied |= box(x, y, *annulus_point(rng, 3.0, 12.0), rng.uniform(0.4, 1.5),
                        rng.uniform(0.4, 1.5), rng.uniform(-np.pi, np.pi))
    return occupied


DRAW = {'pillars': pillars, 'doorways': doorways, 'corridors': corridors, 'clutter': clutter}


def draw(family, rng, density, goals):
    """Return one map's obstacle cells (H, W), the goals' discs kept free."""
    x, y = grid()
    occupied = DRAW[family](x, y, rng, density)
    for gx, gy, _ in goals:
        occupied &= ~disc(x, y, gx, gy, GOAL_FREE)
    return occupied


def write(path, occupied):
    """Write ``occupied`` (H, W) as a nav2 map: ``path`` (.yaml) and its .pgm beside it."""
    image = os.path.splitext(path)[0] + '.pgm'
    Image.fromarray(np.where(occupied, 0, 254).astype(np.uint8)).save(image)
    with open(path, 'w', encoding='utf-8') as fh:
        yaml.safe_dump({'image': os.path.basename(image), 'resolution': RESOLUTION,
                        'origin': [-SIZE / 2, -SIZE / 2, 0.0], 'occupied_thresh': 0.65,
                        'free_thresh': 0.196, 'negate': 0, 'mode': 'trinary'}, fh,
                       sort_keys=False)


def accepted(cfg, seeds):
    """
    Tell whether the map of ``cfg`` is usable for every seed of ``seeds``.

    As formation-sim takes it, and with every goal reachable from its robot's start keeping
    the routes' least clearance.
    """
    obstacles = occupancy_map.of_config(cfg)
    router, least = Router(obstacles), 0.5 * cfg.bump_a
    for seed in seeds:
        run = params.validate({'seed': seed}, cfg)
        starts, goals = scenario.from_config(run), formations.make(run)
        try:
            refuse_unreachable(run, ControlLoop(run, starts, obstacles=obstacles)
                               .set_goals(goals))
        except params.ConfigError:
            return False
        if any(router.route(s[:2], g[:2], least) is None for s, g in zip(starts, goals)):
            return False
    return True


def make_map(family, index, density, folder, base, seeds):
    """Return the path of map ``index`` of ``family``: drawn until accepted (seeded)."""
    rng = np.random.default_rng([zlib.crc32(family.encode()), index])
    path = os.path.join(folder, f'{family}_{index}.yaml')
    goals = formations.make(base)
    for _ in range(ATTEMPTS):
        write(path, draw(family, rng, density, goals))
        if accepted(params.validate({'map': os.path.abspath(path)}, base), seeds):
            return path
    raise SystemExit(f'maps.py: no usable {family} map {index} in {ATTEMPTS} draws: lower '
                     '--density')


def detours(cfg, seeds):
    """
    Return, per robot of each seed, its planned clear car path's length over L_RS (M17).

    The path the law's planner (M23) finds from the start to the goal on the map, against
    the shortest car path with the obstacles ignored: how much of a run's path efficiency
    the map itself asks for (the plans are not proved shortest: a lower bound's estimate).
    """
    obstacles = occupancy_map.of_config(cfg)
    radius = reeds_shepp.PLAN_FACTOR * cfg.turning_radius
    planner = car_path.CarPlanner(obstacles, cfg.body, radius, 0.5 * cfg.bump_a, cfg.bump_a)
    ratios = []
    for seed in seeds:
        run = params.validate({'seed': seed}, cfg)
        for start, goal in zip(scenario.from_config(run)[:, :3], formations.make(run)):
            path = planner.plan(start, goal)
            if path is not None:
                ratios.append(sum(abs(length) for _, length in path)
                              / reeds_shepp.shortest_length(start, goal,
                                                            cfg.turning_radius)[0])
    return ratios


def median_t_conv(rows):
    t = [r['t_conv'] for r in rows if r['converged']]
    return float(np.median(t)) if t else None


def family_line(family, rows, reference, detour):
    """
    One tally line of a family's runs.

    ``reference`` the no-map t_conv median, ``detour`` the ratios of detours().
    """
    converged = sum(r['converged'] for r in rows)
    median = median_t_conv(rows)
    ratio = '-' if median is None or not reference else f'{median / reference:.2f}x'
    efficiency = [r['path_efficiency']['mean'] for r in rows if r['path_efficiency']]
    clearance = min(r['min_obstacle_clearance'] for r in rows)
    return (f'{family:10s} {converged}/{len(rows)} converged ({100 * converged / len(rows):.1f} '
            f"%), {sum(r['collisions'] > 0 for r in rows)} with collision, "
            f"{sum(r['obstacle_contacts'] > 0 for r in rows)} with obstacle contact (min "
            f'clearance {clearance:.3f} m), t_conv median '
            f"{'-' if median is None else f'{median:.1f}'} s ({ratio} the no-map median), "
            f'path efficiency mean {np.mean(efficiency):.2f} (the maps ask for '
            f'{np.mean(detour):.2f}: planned clear car paths / L_RS)')


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--families', default=','.join(FAMILIES))
    p.add_argument('--maps', type=int, default=25, help='maps per family (default 25)')
    p.add_argument('--first-map', type=int, default=0,
                   help='index of the first map of each family (default 0; the law is tuned '
                   'on maps from 100 on)')
    p.add_argument('--seeds', default='0:4', help='seeds A:B of each map (default 0:4)')
    p.add_argument('--density', type=float, default=1.0)
    p.add_argument('--num-robots', type=int, default=8)
    p.add_argument('--duration', type=float, default=90.0)
    p.add_argument('--settle-time', type=float, default=5.0,
                   help='a run ends this long after it converged (default 5 s)')
    p.add_argument('--jobs', type=int, default=2)
    p.add_argument('--out', default='bench_out/maps')
    args = p.parse_args(argv)
    families = args.families.split(',')
    unknown = sorted(set(families) - set(FAMILIES))
    if unknown:
        p.error(f"--families {','.join(unknown)}: allowed {', '.join(FAMILIES)}")
    seeds = list(params.parse_range('--seeds', args.seeds))
    base = params.validate({'num_robots': args.num_robots, 'duration': args.duration,
                            'settle_time': args.settle_time})
    maps = os.path.join(args.out, 'maps')
    os.makedirs(maps, exist_ok=True)
    plain = os.path.join(args.out, 'no_map')
    os.makedirs(plain, exist_ok=True)
    reference = median_t_conv(cli.batch(base, seeds, plain, args.jobs, False))
    lines = [f"{'no map':10s} t_conv median {reference:.1f} s"]
    for family in families:
        rows, detour = [], []
        for index in range(args.first_map, args.first_map + args.maps):
            path = make_map(family, index, args.density, maps, base, seeds)
            cfg = params.validate({'map': os.path.abspath(path)}, base)
            out = os.path.join(args.out, family, str(index))
            os.makedirs(out, exist_ok=True)
            rows += cli.batch(cfg, seeds, out, args.jobs, False)
            detour += detours(cfg, seeds)
        lines.append(family_line(family, rows, reference, detour))
        print(lines[-1], flush=True)
    print('\n'.join(['', f'N = {args.num_robots}, {args.duration:g} s, seeds {args.seeds}, '
                     f'{args.maps} maps a family, density {args.density:g}:', *lines]))
    return 0


if __name__ == '__main__':
    sys.exit(main())
