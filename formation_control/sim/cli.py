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

"""`formation-sim`: the in-process simulator from the command line, one run or a seed batch."""
from concurrent.futures import ProcessPoolExecutor
import csv
import os
import sys

import numpy as np

from ..arg_parser import add_formation_path, numbers, OneLineParser
from ..core import param_tables, params

SUMMARY_COLUMNS = ('seed', 'converged', 't_conv', 'min_separation', 'collisions',
                   'max_position_error', 'max_heading_error_deg', 'max_abs_v', 'max_abs_omega',
                   'max_abs_phi', 'safety_cuts', 'path_efficiency_mean', 'path_efficiency_max',
                   't_conv_lower_bound', 'min_obstacle_clearance', 'obstacle_contacts',
                   'min_intruder_distance', 'intruder_contacts', 'capture_time',
                   'slot_error_p95', 'slot_error_max', 'shape_error_max')


def parser():
    p = OneLineParser(prog='formation-sim', description=__doc__)
    p.add_argument('--controller', choices=param_tables.CONTROLLER_CHOICES,
                   help='control law (default: pose; seed: the old name of paper)')
    p.add_argument('--model', choices=('car', 'chained'), help='robot model (default: car)')
    p.add_argument('--chain-states', type=int, help='states n of a chained agent (eq. 9)')
    p.add_argument('--num-robots', type=int, help='number of robots N (default 8)')
    p.add_argument('--seed', type=int, help='random seed of the initial poses (default 0)')
    p.add_argument('--seeds', help='a batch of seeds A:B (A included, B excluded)')
    p.add_argument('--duration', type=float, help='simulated time [s] (default 60): the '
                   'longest a run lasts')
    p.add_argument('--settle-time', type=float, metavar='S',
                   help='end a run once every robot has held its goal for S s (default 0: '
                        'run the whole duration)')
    p.add_argument('--rate-hz', type=float, help='control rate [Hz] (default 50)')
    p.add_argument('--hold-jitter', type=float, metavar='J',
                   help='hold each input a time drawn from 1 to J control periods, as late '
                        'ticks do (default 1: none)')
    p.add_argument('--formation', choices=param_tables.FORMATIONS, help='goal formation')
    p.add_argument('--formation-radius', type=float, help='polygon radius R_f [m]')
    add_formation_path(p, 'when the centre sets off [s] (default 15: the team first docks '
                       'at its first slots)')
    p.add_argument('--init-radius', type=float, help='initial disc radius [m]')
    p.add_argument('--stage-path', choices=param_tables.STAGE_PATHS,
                   help='pose law: STAGE along the shortest car path (reeds_shepp, default) '
                        'or by the polar law (polar)')
    p.add_argument('--safety-filter', choices=param_tables.SAFETY_FILTER,
                   help='sample-time safety filter (default auto: on for the pose law)')
    p.add_argument('--map', help='nav2 map YAML of static obstacles (e.g. config/maps/'
                                 'pillars.yaml)')
    p.add_argument('--intruder', type=numbers('--intruder'), metavar='X0,Y0,HEADING,SPEED[,R]',
                   help='a robot that ignores the team, on a straight line (or a circle of '
                        'turn radius R, + to the left) [m, rad, m/s]')
    p.add_argument('--config', help='YAML parameter file (flat or /**: ros__parameters:)')
    p.add_argument('--out', default='sim_out', help='output folder (default sim_out)')
    p.add_argument('--jobs', type=int, default=1, help='parallel processes for a batch')
    p.add_argument('--no-figures', action='store_true', help='skip the PNG figures')
    p.add_argument('--animate', action='store_true',
                   help='also an animation of the run (with --seeds: of each seed, in its '
                        'folder): run.mp4 (ffmpeg present) or run.gif')
    return p


def overrides(args):
    names = ('controller', 'model', 'chain_states', 'num_robots', 'seed', 'duration',
             'settle_time', 'rate_hz', 'hold_jitter', 'formation', 'formation_radius',
             'init_radius', 'safety_filter', 'map', 'intruder', 'stage_path', 'formation_path',
             'formation_speed', 'formation_start')
    return {n: getattr(args, n) for n in names if getattr(args, n) is not None}


# runs stepped together at most (simulator.Simulation), and robots in one batch: past ~64
# robots the cost per robot no longer falls, while each run's figure history takes memory
BATCH_MAX, BATCH_ROBOTS = 32, 512


def _chunk(job):
    from . import simulator
    cfg, seeds, out_dirs, plots, animate = job
    for out_dir in out_dirs:
        os.makedirs(out_dir, exist_ok=True)
    return simulator.run_seeds(cfg, seeds, out_dirs, plots=plots, animate=animate)


def chunks(seeds, jobs, batch_max=BATCH_MAX):
    """
    Split ``seeds`` into batches for ``jobs`` processes: each process as many, equal sizes.

    At most ``batch_max`` seeds a batch (1: each seed alone).
    """
    count = jobs * -(-len(seeds) // (jobs * batch_max))
    size = -(-len(seeds) // count)
    return [seeds[k:k + size] for k in range(0, len(seeds), size)]


def batch(cfg, seeds, out, jobs, plots, animate=False):
    """
    Every seed into out/seed_K, a row each in out/seeds.csv; returns the summaries.

    ``animate``: each seed's animation in its folder too.

    The seeds run in batches (simulator.run_seeds) of at most BATCH_MAX seeds and
    BATCH_ROBOTS robots, one seed each with jittered holds (their sample times differ by
    seed); each batch's rows are written as it ends.
    """
    jobs = max(1, jobs)
    most = min(BATCH_MAX, max(1, BATCH_ROBOTS // cfg.num_robots))
    groups = chunks(list(seeds), jobs, most if cfg.hold_jitter == 1.0 else 1)
    work = [(cfg, group, [os.path.join(out, f'seed_{s}') for s in group], plots, animate)
            for group in groups]
    rows = []
    with open(os.path.join(out, 'seeds.csv'), 'w', newline='', encoding='utf-8') as fh:
        w = csv.DictWriter(fh, SUMMARY_COLUMNS, extrasaction='ignore')
        w.writeheader()
        with ProcessPoolExecutor(jobs) as pool:
            for s in (s for done in pool.map(_chunk, work) for s in done):
                efficiency = s['path_efficiency'] or {}
                w.writerow({**s, 'path_efficiency_mean': efficiency.get('mean'),
                            'path_efficiency_max': efficiency.get('max'), **_slot_columns(s)})
                fh.flush()
                rows.append(s)
                t_conv = '-' if s['t_conv'] is None else f"{s['t_conv']:.2f} s"
                print(f"  seed {s['seed']}: converged={s['converged']} t_conv={t_conv} "
                      f"min_sep={s['min_separation']:.3f}", file=sys.stderr, flush=True)
    return rows


def _slot_columns(summary):
    """Return a moving formation's seeds.csv columns of ``summary``, {} for fixed goals."""
    error = summary.get('formation_error') or {}
    slot, shape = error.get('slot', {}), error.get('shape', {})
    return ({} if not error else
            {'capture_time': error['capture_time'], 'slot_error_p95': slot.get('p95'),
             'slot_error_max': slot.get('max'), 'shape_error_max': shape.get('max')})


def _moving(rows):
    """Return ', captured K/N, slot error p95 ...' of a moving formation's runs, else ''."""
    errors = [r['formation_error'] for r in rows if 'formation_error' in r]
    if not errors:
        return ''
    caught = [e for e in errors if e and e['capture_time'] is not None]
    if not caught:
        return f', captured 0/{len(errors)}'
    p95 = [e['slot']['p95'] for e in caught]
    return (f', captured {len(caught)}/{len(errors)} (capture time median '
            f"{np.median([e['capture_time'] for e in caught]):.1f} s), slot error p95 "
            f'median {np.median(p95):.3f} m worst {max(p95):.3f} m')


def tally(rows, cfg):
    """
    One line over the runs: converged, collisions, separation, t_conv, bounds, and paths.

    Path efficiency (M17): the mean over robots and runs of distance driven / shortest car
    path, the worst robot's; t_conv over its lower bound (the longest shortest path at full
    speed), median over the converged runs. With a map, the least clearance to it and the
    runs with a contact; with an intruder, the same of the distance to it; with a moving
    formation, the runs captured and their slot errors (the 95th percentile of each run).
    """
    conv = [r for r in rows if r['converged']]
    t = sorted(r['t_conv'] for r in conv)
    median = f'{np.median(t):.1f}' if t else '-'
    longest = f'{t[-1]:.1f}' if t else '-'
    efficiency = [r['path_efficiency'] for r in rows if r['path_efficiency']]
    paths = ('-' if not efficiency else
             f"{np.mean([e['mean'] for e in efficiency]):.2f} "
             f"(worst robot {max(e['max'] for e in efficiency):.2f})")
    ratio = [r['t_conv'] / r['t_conv_lower_bound'] for r in conv if r['t_conv_lower_bound']]
    slowdown = f'{np.median(ratio):.2f}' if ratio else '-'
    return (f'{cfg.controller}: {len(conv)}/{len(rows)} converged, '
            f"{sum(r['collisions'] > 0 for r in rows)} with collision, "
            f"min separation {min(r['min_separation'] for r in rows):.3f} m, "
            f't_conv median {median} s max {longest} s, '
            f"max |V| {max(r['max_abs_v'] for r in rows):.3f}, "
            f"max |omega| {max(r['max_abs_omega'] for r in rows):.3f}, "
            f"max |phi| {max(r['max_abs_phi'] for r in rows):.3f}, "
            f'path efficiency {paths}, t_conv / lower bound median {slowdown}'
            + _nearest('obstacle', 'min_obstacle_clearance', 'obstacle_contacts', rows)
            + _nearest('intruder', 'min_intruder_distance', 'intruder_contacts', rows)
            + _moving(rows))


def _nearest(what, distance, contacts, rows):
    """Return ', min <what> ... X m, K with <what> contact', or '' where none was measured."""
    measured = [r[distance] for r in rows if r.get(distance) is not None]
    if not measured:
        return ''
    name = distance.replace('min_', 'min ').replace('_', ' ')
    return (f', {name} {min(measured):.3f} m, '
            f'{sum(r[contacts] > 0 for r in rows)} with {what} contact')


def main(argv=None):
    args = parser().parse_args(argv)
    # imported once the arguments parse: --help answers without loading scipy
    from . import simulator
    from ..core import formations, scenario
    try:
        cfg = params.load(args.config, overrides(args))
        seeds = params.parse_range('--seeds', args.seeds) if args.seeds else None
        formations.make(cfg)           # an unreachable formation or start: refused here
        scenario.from_config(cfg)
        if cfg.map:     # a bad map, or a goal it leaves no room at: refused before any write
            simulator.Simulation(cfg)
        os.makedirs(args.out, exist_ok=True)
        if seeds is None:
            rows = [simulator.run(cfg, args.out, progress=True, plots=not args.no_figures,
                                  animate=args.animate)]
        else:
            rows = batch(cfg, seeds, args.out, args.jobs, not args.no_figures, args.animate)
    except params.ConfigError as exc:
        print(f'formation-sim: error: {exc}', file=sys.stderr)
        return 2
    print(tally(rows, cfg))
    return 0


if __name__ == '__main__':
    sys.exit(main())
