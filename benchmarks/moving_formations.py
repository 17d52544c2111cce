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
Moving formations against their targets: seeded sweeps in the simulator, then distributed.

    python3 benchmarks/moving_formations.py --seeds 0:100 --jobs 2     # the sweeps (~6 min)
    python3 benchmarks/moving_formations.py --no-sweeps --distributed  # formation-launch only

The path: an S-curve of two opposite arcs of radius 15 m joined by straights, 59 m
(S_CURVE). The scenarios: the paper's 8 robots on a polygon of radius 5 m at 0.5 and at
1.0 m/s, a convoy of 6 in a line 3 m apart (config/convoy.yaml) at 1.0 m/s, each after
formation_start = 15 s of docking at its first slots; and the polygon at 0.5 m/s captured
straight from the start disc (formation_start = 0). A run passes if it is captured (every
slot error below 0.5 m from some instant of the drive on), docks at its last slots (1 cm /
1 deg) and has no collision; printed per scenario: the runs that pass, the worst and the
median 95th-percentile slot error after capture against the target, the capture times.

--distributed: the 8 robots at 0.5 m/s through formation-launch (one process per agent),
beside the simulator's run of the same seed, their slot errors' ratio (target <= 1.5); then
the same with agent 3 killed 10 s into the drive and restarted (--restart).
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from formation_control.core import params
from formation_control.ros.launching.ros_env import private_domain_env
from formation_control.sim import cli, simulator
import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONVOY = params.load(os.path.join(ROOT, 'config', 'convoy.yaml')).values
S_CURVE = [0.0, 0.0, 21.64, 0.0, 28.47, 20.54, 50.11, 20.54]
POLYGON = {'formation_radius': 5.0, 'formation_path': S_CURVE, 'duration': 200.0,
           'settle_time': 2.0}
# name: (overrides, target for the 95th-percentile slot error after capture [m])
SCENARIOS = {
    'polygon, 0.5 m/s': ({**POLYGON, 'formation_speed': 0.5}, 0.15),
    'polygon, 1.0 m/s': ({**POLYGON, 'formation_speed': 1.0}, 0.3),
    'convoy of 6, 1.0 m/s': ({**CONVOY, 'formation_speed': 1.0}, 0.3),
    'polygon, 0.5 m/s, from the start disc': (
        {**POLYGON, 'formation_speed': 0.5, 'formation_start': 0.0}, 0.15),
}


def passed(summary):
    """Tell whether a run passed: captured, docked at its last slots, no collision."""
    error = summary['formation_error']
    return bool(error and error['capture_time'] is not None and summary['converged']
                and summary['collisions'] == 0)


def sweep(name, overrides, target, seeds, jobs, out):
    """Run ``seeds`` of a scenario through formation-sim's batch; print its line."""
    rows = cli.batch(params.validate(overrides), seeds, out, jobs, plots=False)
    ok = [r for r in rows if passed(r)]
    p95 = np.array([r['formation_error']['slot']['p95'] for r in ok])
    capture = np.array([r['formation_error']['capture_time'] for r in ok])
    worst = f'{p95.max():.3f}' if len(p95) else '-'
    print(f'{name}: {len(ok)}/{len(rows)} pass (captured, docked, no collision); slot error '
          f'p95 worst {worst} m, median {np.median(p95) if len(p95) else 0:.3f} m (target '
          f'<= {target:g}); capture median {np.median(capture) if len(capture) else 0:.1f} s, '
          f'max {capture.max() if len(capture) else 0:.1f} s; failed seeds '
          f'{[r["seed"] for r in rows if not passed(r)]}', flush=True)


def launch(overrides, out, kill_after=None):
    """Run formation-launch on ``overrides`` into ``out``; return its summary.json."""
    config = os.path.join(out, 'scenario.yaml')
    os.makedirs(out, exist_ok=True)
    with open(config, 'w', encoding='utf-8') as fh:
        yaml.safe_dump({'/**': {'ros__parameters': overrides}}, fh)
    run = os.path.join(out, 'run')
    argv = [shutil.which('formation-launch'), '--config', config, '--out', run]
    proc = subprocess.Popen(argv + (['--restart'] if kill_after else []),
                            env=private_domain_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    if kill_after:
        _kill_agent_at(proc, run, kill_after, agent=3)
    text, _ = proc.communicate(timeout=overrides['duration'] + 300)
    print('   ', text.strip().splitlines()[-1], flush=True)
    with open(os.path.join(run, 'summary.json'), encoding='utf-8') as fh:
        return json.load(fh)


def _kill_agent_at(proc, run, t, agent):
    """SIGKILL agent ``agent``'s process once the run's status says t [s] has passed."""
    status = os.path.join(run, 'status.json')
    while proc.poll() is None:
        try:
            with open(status, encoding='utf-8') as fh:
                if json.load(fh).get('t', 0.0) >= t:
                    break
        except (OSError, ValueError):
            pass
        time.sleep(0.1)
    found = subprocess.run(['pgrep', '-f', f'robot_id:={agent}'], capture_output=True,
                           text=True).stdout.split()
    for pid in found:
        os.kill(int(pid), signal.SIGKILL)


def distributed(out):
    """Run the 8 robots at 0.5 m/s distributed beside the simulator; then with a restart."""
    overrides = {**POLYGON, 'formation_speed': 0.5, 'duration': 160.0}
    alone = simulator.run(params.validate(overrides), None, plots=False)
    for label, kill in (('formation-launch', None), ('formation-launch --restart, agent 3 '
                                                     'killed at t = 25 s', 25.0)):
        summary = launch(overrides, os.path.join(out, 'restart' if kill else 'plain'), kill)
        error = summary.get('formation_error') or {}
        print(f'{label}: converged {summary["converged"]}, collisions '
              f'{summary["collisions"]}; {_against(error, alone["formation_error"])}',
              flush=True)


def _against(error, sim):
    """Return a distributed run's capture time and slot errors beside the simulator's."""
    if not error.get('slot'):
        return 'no slot error measured'
    slot, ref = error['slot'], sim['slot']
    said = (f"capture {error['capture_time']:.1f} s (the simulator {sim['capture_time']:.1f} "
            f"s), slot error median / p95 {1e3 * slot['median']:.3f} / {1e3 * slot['p95']:.2f}"
            f" mm against the simulator's {1e3 * ref['median']:.3f} / {1e3 * ref['p95']:.2f} "
            f"mm: p95 x{slot['p95'] / ref['p95']:.2f}")
    track, ref_track = error.get('tracking'), sim.get('tracking')
    if not (track and ref_track):
        return said + '; never tracked within 5 cm'
    return (said + f"; tracking (within 5 cm from {track['time']:.1f} s, the simulator "
            f"{ref_track['time']:.1f} s) p95 {1e3 * track['slot']['p95']:.2f} against "
            f"{1e3 * ref_track['slot']['p95']:.2f} mm: x"
            f"{track['slot']['p95'] / ref_track['slot']['p95']:.2f} (target <= 1.5)")


def main(argv=None):
    """Run the sweeps, and with --distributed the formation-launch runs."""
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--seeds', default='0:100', help='seeds A:B of each sweep')
    p.add_argument('--no-sweeps', action='store_true', help='skip the sweeps')
    p.add_argument('--jobs', type=int, default=2, help='processes for the sweeps')
    p.add_argument('--distributed', action='store_true',
                   help='also the formation-launch runs (about 6 min)')
    p.add_argument('--out', default='', help='keep the runs here (default: a temporary folder)')
    args = p.parse_args(argv)
    seeds = params.parse_range('--seeds', args.seeds)
    out = args.out or tempfile.mkdtemp(prefix='moving_formations_')
    if not args.no_sweeps:
        for k, (name, (overrides, target)) in enumerate(SCENARIOS.items()):
            folder = os.path.join(out, f'sweep_{k}')
            os.makedirs(folder, exist_ok=True)
            sweep(name, overrides, target, seeds, args.jobs, folder)
    if args.distributed:
        distributed(out)
    print(f'runs in {out}', file=sys.stderr)


if __name__ == '__main__':
    main()
