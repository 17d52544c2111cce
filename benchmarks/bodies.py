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
Bodies and brakes, checked from the records: body overlap and acceleration in trajectory.csv.

    python benchmarks/bodies.py --config config/racecar.yaml --seeds 0:100

runs formation-sim on the seeds (unless --records names a batch folder already written),
then recomputes from each seed's trajectory.csv, with shapely and the footprint of the
configuration: the least gap between any two bodies at any sample, and the largest speed
change per second between samples, against max_acceleration / max_deceleration.
"""
import argparse
import json
from pathlib import Path
import subprocess
import tempfile

from formation_control.core import footprint, params
from formation_control.sim.recording import read_trajectory
import numpy as np
from shapely import affinity, geometry

NEAR = 0.5      # m: body gaps below this are found exactly


def body_at(polygon, pose):
    shape = affinity.rotate(geometry.Polygon(polygon), pose[2], origin=(0, 0), use_radians=True)
    return affinity.translate(shape, pose[0], pose[1])


def least_gap(polygon, poses):
    """
    Return the least shapely distance between two bodies at poses (T, N, 3).

    Only pairs whose axles are closer than 2 reach + NEAR are measured: the others' gaps
    exceed NEAR, so gaps below it (and every overlap) are exact.
    """
    reach = float(np.hypot(*polygon.T).max())
    i, j = np.triu_indices(poses.shape[1], 1)
    axles = np.hypot(*(poses[:, i, :2] - poses[:, j, :2]).transpose(2, 0, 1))
    least = np.inf
    for k, p in zip(*np.nonzero(axles < 2.0 * reach + NEAR)):
        a, b = poses[k, i[p]], poses[k, j[p]]
        least = min(least, body_at(polygon, a).distance(body_at(polygon, b)))
    return least


def check_seed(folder, cfg):
    t, poses, v = trajectory_arrays(folder / 'trajectory.csv')
    gap = least_gap(footprint.parse(cfg.footprint), poses)
    rate = np.abs(np.diff(v, axis=0)) / np.diff(t)[:, None]
    summary = json.loads((folder / 'summary.json').read_text())
    return gap, float(rate.max()), summary['converged']


def trajectory_arrays(path):
    t, poses, _, u = read_trajectory(path)
    return t, poses, u[:, :, 0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--config', required=True)
    parser.add_argument('--seeds', default='0:100')
    parser.add_argument('--duration', default='60')
    parser.add_argument('--records', help='a batch folder formation-sim wrote (skip the run)')
    args = parser.parse_args()
    cfg = params.load(args.config)
    out = Path(args.records or tempfile.mkdtemp(prefix='bodies_'))
    if not args.records:
        subprocess.run(['formation-sim', '--config', args.config, '--seeds', args.seeds,
                        '--duration', args.duration, '--no-figures', '--jobs', '2',
                        '--out', str(out)],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    first, last = (int(x) for x in args.seeds.split(':'))
    results = [check_seed(out / f'seed_{s}', params.validate({'seed': s}, cfg))
               for s in range(first, last)]
    gaps, rates, converged = zip(*results)
    limit = max(cfg.acceleration_limits)
    print(f'{args.config}, seeds {args.seeds} (records in {out}): {sum(converged)}/'
          f'{len(results)} converged; least body gap {min(gaps):.3f} m (overlaps: '
          f'{sum(g <= 0.0 for g in gaps)} seeds); '
          f'largest |dv/dt| between samples {max(rates):.3f} m/s^2 (limit {limit:g})')
    for s, (gap, rate, ok) in zip(range(first, last), results):
        if not ok or gap <= 0.0 or rate > limit + 1e-6:
            print(f'  seed {s}: converged {ok}, least body gap {gap:.3f} m, |dv/dt| {rate:.3f}')


if __name__ == '__main__':
    main()
