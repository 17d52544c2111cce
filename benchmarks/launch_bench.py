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
The distributed system under load, measured from outside by a probe node and /proc.

`formation-launch` for N = 8, 16, 32 at the default rate:

    python benchmarks/launch_bench.py                     # N = 8 16 32, 30 s each
    python benchmarks/launch_bench.py --agents-per-process 1 8     # both layouts, side by side
    python benchmarks/launch_bench.py --sizes 16 --rate-hz 10 --largest --agents-per-process 1 8
    python benchmarks/launch_bench.py --sizes 64 --rate-hz 20 --agents-per-process 8 --shm

The team is the issue's scaled scenario: goals on a circle of radius max(10, 0.625 N) m
(10 m at N = 8 and 16, 20 m at 32, 40 m at 64), starts in a disc of radius sqrt(N/8) m.

Per run: the achieved control rate of each agent (mean and min over agents), the control
loop's jitter (p50/p99 of the interval between an agent's telemetry samples, stamped with
the agent's own clock), the pose age (probe receive time minus the send time the agent
stamps on its telemetry side channel, published with the same QoS right after the pose),
CPU % of the agents and the supervisor, peak RSS, whether every agent held >= 95 % of the
rate, and the run's outcome from its summary.json. Figures only.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
from std_msgs.msg import Float64MultiArray
import yaml

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', 'test'))
from ros_harness import Probe, processes_in_domain  # noqa: E402, I100

from formation_control.ros.wire import TELEMETRY  # noqa: E402, I100
from formation_control.ros.launching.ros_env import (private_domain_env,  # noqa: E402, I100
                                                     shipped_config)

SEND = TELEMETRY.index('send_time')
CLK_TCK = os.sysconf('SC_CLK_TCK')


class Listener:
    """Telemetry of every agent: (probe receive wall time, agent send wall time)."""

    def __init__(self, env, n):
        self.probe = Probe(env)
        self.wall_offset = time.time() - time.monotonic()
        self.n = n
        for i in range(n):
            self.probe.record(f'/robot_{i}/telemetry', Float64MultiArray)

    @property
    def samples(self):
        return {i: [(t + self.wall_offset, m.data[SEND])
                    for t, m in self.probe.messages(f'/robot_{i}/telemetry')]
                for i in range(self.n)}

    def close(self):
        self.probe.close()


def cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as fh:
        fields = fh.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def peak_rss_mb(pid):
    with open(f'/proc/{pid}/status') as fh:
        for line in fh:
            if line.startswith('VmHWM:'):
                return int(line.split()[1]) / 1024
    return float('nan')


def scaled_config(folder, n, telemetry_hz=None):
    """
    Return the scaled team: goals on radius max(10, 0.625 N), starts in radius sqrt(N/8).

    ``telemetry_hz``: the agents' telemetry_rate_hz, the control rate, where they have one
    (a reference commit's agents publish it every tick): the rate and the jitter are
    measured from it.
    """
    values = {'formation_radius': max(10.0, 0.625 * n), 'init_radius': math.sqrt(n / 8.0)}
    if telemetry_hz is not None:
        values['telemetry_rate_hz'] = float(telemetry_hz)
    path = os.path.join(folder, 'team.yaml')
    with open(path, 'w', encoding='utf-8') as fh:
        yaml.safe_dump({'/**': {'ros__parameters': values}}, fh)
    return path


def run(n, duration, rate_hz, per_process=1, shm=False, launcher=None, extra_env=None,
        cwd=None, telemetry=True):
    """
    Run one team through ``launcher`` (argv; default formation-launch) and measure it.

    ``telemetry``: set the agents' telemetry_rate_hz to the control rate (False for a tree
    whose agents have no such parameter and publish it every tick).

    ``extra_env`` is added to the team's environment, and the launcher runs in ``cwd``
    (reference_compare.py: PYTHONPATH, and a folder without a formation_control package).
    """
    env = private_domain_env(shm_profile=shipped_config('fastdds_shm.xml') if shm else None)
    os.environ.update(env)             # the probe joins the same transport as the team
    env = {**env, **(extra_env or {})}
    out = tempfile.mkdtemp(prefix=f'bench{n}_')
    listener = Listener(env, n)
    config = scaled_config(out, n, rate_hz if telemetry else None)
    with open(os.path.join(out, 'stderr.txt'), 'w', encoding='utf-8') as err:
        proc = subprocess.Popen([*(launcher or [shutil.which('formation-launch')]),
                                 '--num-robots', str(n),
                                 '--duration', str(duration), '--rate-hz', str(rate_hz),
                                 '--agents-per-process', str(per_process),
                                 '--config', config, *(['--shm'] if shm else []),
                                 '--out', os.path.join(out, 'run')], env=env, cwd=cwd,
                                stdout=subprocess.DEVNULL, stderr=err)
    cpu0, t_cpu0, peak, cpu = {}, None, {}, None
    window = (duration * 0.3, duration * 0.7)     # measure in the middle of the run
    started = time.monotonic()
    while proc.poll() is None:
        time.sleep(0.5)
        elapsed = time.monotonic() - started
        kids = {pid: argv for pid, (argv, _) in processes_in_domain(env['ROS_DOMAIN_ID']).items()
                if '-m' in argv}
        for pid in kids:
            try:
                peak[pid] = (kids[pid], peak_rss_mb(pid))
            except OSError:
                pass
        if t_cpu0 is None and all(listener.samples.values()) and elapsed > 10 + window[0]:
            t_cpu0, cpu0 = time.monotonic(), {p: cpu_seconds(p) for p in kids}
            t0_wall = time.time()
        if t_cpu0 is not None and time.monotonic() - t_cpu0 > window[1] - window[0]:
            t_cpu1 = time.monotonic()
            cpu = {p: (cpu_seconds(p) - c) / (t_cpu1 - t_cpu0) for p, c in cpu0.items()
                   if p in kids}
            t1_wall = time.time()
            break
    proc.wait()
    listener.close()
    if proc.returncode == 2:          # a layout the launcher refuses (e.g. too many processes)
        with open(os.path.join(out, 'stderr.txt'), encoding='utf-8') as fh:
            refused = fh.read().strip()
        shutil.rmtree(out, ignore_errors=True)
        return {'n': n, 'k': per_process, 'holds': False, 'refused': refused}
    if cpu is None:
        raise SystemExit(f'N = {n}: the run ended before the measurement window; agents heard: '
                         f'{sum(map(bool, listener.samples.values()))}/{n}')
    rates, jitter, age = [], [], []
    for i, samples in listener.samples.items():
        sel = np.array([s for s in samples if t0_wall <= s[0] <= t1_wall])
        if len(sel) < 2:
            rates.append(0.0)
            continue
        rates.append((len(sel) - 1) / (sel[-1, 1] - sel[0, 1]))
        jitter.extend(np.abs(np.diff(sel[:, 1]) - 1.0 / rate_hz))
        age.extend(sel[:, 0] - sel[:, 1])
    agents = [c for p, c in cpu.items() if is_module(peak[p][0], 'agent_node', 'agent_group')]
    sup = [c for p, c in cpu.items() if is_module(peak[p][0], 'supervisor_node')]
    rss = [r for _, r in peak.values()]
    try:
        with open(os.path.join(out, 'run', 'summary.json'), encoding='utf-8') as fh:
            outcome = json.load(fh)
    except (OSError, ValueError):
        outcome = {}
    shutil.rmtree(out, ignore_errors=True)
    return {'n': n, 'k': per_process, 'rate_mean': np.mean(rates), 'rate_min': np.min(rates),
            'jitter_p50_ms': 1e3 * np.percentile(jitter, 50),
            'jitter_p99_ms': 1e3 * np.percentile(jitter, 99),
            'age_p50_ms': 1e3 * np.percentile(age, 50), 'age_p99_ms': 1e3 * np.percentile(age, 99),
            'agent_cpu_pct': 100 * np.mean(agents), 'all_cpu_pct': 100 * sum(cpu.values()),
            'supervisor_cpu_pct': 100 * sum(sup), 'peak_rss_mb': max(rss),
            'holds': np.min(rates) >= 0.95 * rate_hz, 'converged': outcome.get('converged'),
            't_conv': outcome.get('t_conv'), 'min_separation': outcome.get('min_separation')}


def is_module(argv, *names):
    """Whether ``argv`` runs (python -m) a formation_control module of one of ``names``."""
    module = argv[argv.index('-m') + 1] if '-m' in argv[:-1] else ''
    return module.startswith('formation_control.') and module.rsplit('.', 1)[-1] in names


def describe(r):
    if 'refused' in r:
        return f"{r['n']:>4} {r['k']:>3}  refused: {r['refused']}"
    outcome = ('converged, t_conv %.1f s' % r['t_conv'] if r['converged']
               else 'not converged' if r['converged'] is False else 'no summary')
    if r['min_separation'] is not None:
        outcome += f", min separation {r['min_separation']:.3f} m"
    return (f"{r['n']:>4} {r['k']:>3} {r['rate_mean']:>9.1f} / {r['rate_min']:<7.1f} "
            f"{r['jitter_p50_ms']:>9.2f} / {r['jitter_p99_ms']:<8.2f} "
            f"{r['age_p50_ms']:>10.2f} / {r['age_p99_ms']:<9.2f} "
            f"{r['agent_cpu_pct']:>6.1f} / {r['supervisor_cpu_pct']:.1f} / "
            f"{r['all_cpu_pct']:<6.0f} {r['peak_rss_mb']:>10.0f} "
            f"{'yes' if r['holds'] else 'no':>6}  {outcome}")


def largest(args, k, measure):
    """
    Search the largest N whose every agent holds >= 95 % of the rate.

    Doubling from the first size, then bisection to within an eighth.
    """
    good, bad, n = None, None, args.sizes[0]
    while bad is None:
        if measure(n, k)['holds']:
            good, n = n, 2 * n
        else:
            bad = n
    if good is None:
        return f'none from N = {bad}'
    while bad - good > max(1, good // 8):
        mid = (good + bad) // 2
        good, bad = (mid, bad) if measure(mid, k)['holds'] else (good, mid)
    return f'{good} (N = {bad} did not)'


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--sizes', type=int, nargs='+', default=[8, 16, 32])
    p.add_argument('--duration', type=float, default=30.0)
    p.add_argument('--rate-hz', type=float, default=50.0)
    p.add_argument('--agents-per-process', type=int, nargs='+', default=[1], metavar='K',
                   help='layouts to compare, each run for every size (default 1)')
    p.add_argument('--shm', action='store_true', help='formation-launch --shm')
    p.add_argument('--largest', action='store_true',
                   help='per layout: the largest N holding >= 95 %% of the rate, searched '
                        'from the first size up')
    args = p.parse_args()
    print(f'rate {args.rate_hz:g} Hz, {args.duration:g} s runs'
          f"{', shared memory' if args.shm else ''}, measured over the middle of each run; "
          'K agents per process, CPU per agent process')
    print(f"{'N':>4} {'K':>3} {'rate mean/min [Hz]':>19} {'jitter p50/p99 [ms]':>20} "
          f"{'pose age p50/p99 [ms]':>22} {'CPU agent/sup/all [%]':>22} {'peak RSS [MB]':>14}"
          f" {'>=95%':>6}  outcome")

    def measure(n, k):
        r = run(n, args.duration, args.rate_hz, k, args.shm)
        print(describe(r), flush=True)
        return r
    if args.largest:
        found = {k: largest(args, k, measure) for k in args.agents_per_process}
        for k, text in found.items():
            print(f'largest N at >= 95 % of {args.rate_hz:g} Hz with K = {k}: {text}')
        return
    for n in args.sizes:
        for k in args.agents_per_process:
            measure(n, k)


if __name__ == '__main__':
    main()
