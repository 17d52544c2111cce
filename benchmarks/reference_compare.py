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
This checkout against the reference commit 20d7d38, the same commands side by side in one run.

The reference is exported from this repository's history (git archive) into a temporary
folder and run from there: every command runs in a fresh Python process whose PYTHONPATH
puts that folder (or this checkout) ahead of the installed package, so both see the same
interpreter and libraries and differ only in formation_control. Each pair runs back to back,
reference first; the printed figure is the ratio reference / this (> 1: this is faster).

    python benchmarks/reference_compare.py              # everything; ~12 min on 2 cores
    python benchmarks/reference_compare.py --quick      # 10 s paper run, 10 seeds, ~4 min
    python benchmarks/reference_compare.py --agents-only     # the main job's layout only
    python benchmarks/reference_compare.py --sweep-only      # the 100-seed sweep only
    python benchmarks/reference_compare.py --main-job-only   # the main job only

The main job and its layout are compared against 89bf970 (MAIN_REFERENCE), as their targets
name it: each tree's own formation-launch line of scripts/main.sh, its wall time and its
verdict; and the agents' CPU.

After each single run, the same command in this tree with the law at zero cost
(law_floor.py): the most any faster law, a compiled kernel included, can gain.

The main job's layout (formation-launch, N = 8, one agent process per robot, 50 Hz) is
measured by launch_bench.py's probe for each tree: CPU per agent process, the agents' rate
and the p99 pose age; then messaging_floor.py's CPU per process of the same traffic with
no law and no plant, the least any agent process can cost.

Figures only, no pass/fail: a recorded run is in
docs/benchmarks.md.
"""
import argparse
import csv
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

from formation_control.ros.launching.ros_env import private_domain_env

REFERENCE = '20d7d38'
MAIN_REFERENCE = '89bf970'      # the main job ran the whole 60 s there
ROOT = pathlib.Path(__file__).resolve().parents[1]
# the command-line entry points of each tree (module, function)
ENTRY = {'reference': {'sim': ('formation_control.sim_cli', 'main'),
                       'agent': ('formation_control.agent_node', 'main'),
                       'launch': ('formation_control.launcher', 'main')},
         'this': {'sim': ('formation_control.sim.cli', 'main'),
                  'agent': ('formation_control.ros.entry_points', 'agent'),
                  'launch': ('formation_control.ros.launching.launcher', 'main')},
         'floor': {'sim': ('law_floor', 'main')},
         'main reference': {'launch': ('formation_control.ros.launcher', 'main')}}
# each tree's formation-launch line of scripts/main.sh (without --out)
MAIN_JOB = {'main reference': ['--num-robots', '8', '--seed', '0', '--duration', '60'],
            'this': ['--num-robots', '8', '--seed', '0', '--duration', '60',
                     '--settle-time', '5']}
# runs the entry point, then prints the process's peak resident memory [KiB] on stderr
WRAPPER = ('import importlib, resource, sys\n'
           'module, function = sys.argv[1:3]\n'
           'sys.argv = [sys.argv[0]] + sys.argv[3:]\n'
           'try:\n'
           '    code = getattr(importlib.import_module(module), function)()\n'
           'except SystemExit as exc:\n'
           '    code = exc.code\n'
           'print("peak_kib", resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,\n'
           '      file=sys.stderr)\n'
           'sys.exit(code or 0)\n')


def export_reference(folder, commit=REFERENCE):
    """Write the tree of ``commit`` (default the reference) into ``folder``."""
    archive = subprocess.run(['git', '-C', str(ROOT), 'archive', commit],
                             capture_output=True, check=True).stdout
    subprocess.run(['tar', '-x', '-C', str(folder)], input=archive, check=True)


def main_reference(workdir):
    """Return the folder of MAIN_REFERENCE's tree in ``workdir``, written on first use."""
    folder = pathlib.Path(workdir) / 'main_reference'
    if not folder.exists():
        folder.mkdir()
        export_reference(folder, MAIN_REFERENCE)
    return folder


def timed(tree, path, command, args, cwd, timeout):
    """
    Run entry point ``command`` of ``tree`` (at ``path``) with ``args``: (s, peak MiB, out).

    None if it has not exited after ``timeout`` [s] (the reference's agent starts a node on
    --help).
    """
    env = private_domain_env({**os.environ, 'PYTHONPATH': str(path)})
    start = time.perf_counter()
    try:
        r = subprocess.run([sys.executable, '-c', WRAPPER, *ENTRY[tree][command], *args],
                           cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None
    wall = time.perf_counter() - start
    if r.returncode != 0:
        raise RuntimeError(f'{tree} {command} {" ".join(args)} failed:\n{r.stderr[-2000:]}')
    peak = [line for line in r.stderr.splitlines() if line.startswith('peak_kib')][-1]
    return wall, int(peak.split()[1]) / 1024.0, r.stdout


def compare(name, trees, command, args, workdir, timeout=None):
    """Run the pair, print the line: wall times, their ratio, peak memory."""
    got = {}
    for tree, path in trees.items():
        out = folder(workdir, tree, name)
        out.mkdir()
        out_args = ['--out', str(out)] if command == 'sim' else []
        got[tree] = timed(tree, path, command, [*args, *out_args], out, timeout)
    ref, this = got['reference'], got['this']
    if ref is None or this is None:
        print(f'{name:42s} ' + '   '.join('running after %g s' % timeout if r is None
                                          else f'{r[0]:.2f} s' for r in (ref, this)),
              flush=True)
        return got
    print(f'{name:42s} {ref[0]:8.2f} s {this[0]:8.2f} s   x{ref[0] / this[0]:5.2f}   '
          f'peak {ref[1]:6.0f} / {this[1]:6.0f} MiB', flush=True)
    return got


def compare_with_floor(name, trees, args, workdir):
    """
    Run the pair, then this tree with a law at zero cost (law_floor.py).

    Print the floor and the ratio a law of no cost would give against the reference: the
    most a faster law (a compiled kernel) can reach for this command.
    """
    ref = compare(name, trees, 'sim', args, workdir)['reference']
    out = folder(workdir, 'floor', name)
    out.mkdir()
    path = os.pathsep.join([str(trees['this']), os.path.dirname(os.path.abspath(__file__))])
    floor = timed('floor', path, 'sim', [*args, '--out', str(out)], out, None)
    print(f"{'  the same, the law at zero cost (floor)':42s} {'':10s} {floor[0]:8.2f} s   "
          f'x{ref[0] / floor[0]:5.2f}   (the most any law can reach)', flush=True)


def compare_agents(duration, workdir):
    """
    Run the main job's layout for MAIN_REFERENCE and this tree, back to back.

    Print CPU per agent process, rates and the p99 pose age of each, then the messaging floor.
    """
    # imported here: rclpy in this process would raise every later child's ru_maxrss (a
    # child's high-water mark starts from its parent's at the fork)
    sys.path.insert(0, os.path.dirname(__file__))
    import launch_bench
    reference = main_reference(workdir)
    got = {tree: launch_bench.run(8, duration, 50.0, 1,
                                  launcher=[sys.executable, '-m', ENTRY[tree]['launch'][0]],
                                  extra_env={'PYTHONPATH': str(path)}, cwd=workdir,
                                  telemetry=tree == 'this')
           for tree, path in (('main reference', reference), ('this', ROOT))}
    ref, this = got['main reference'], got['this']
    print(f"{'N = 8, one agent per process, 50 Hz':42s} CPU per agent process "
          f"{ref['agent_cpu_pct']:.1f} / {this['agent_cpu_pct']:.1f} % ({MAIN_REFERENCE} / "
          f"this; this / {MAIN_REFERENCE} {this['agent_cpu_pct'] / ref['agent_cpu_pct']:.2f}); "
          f"rate mean/min {ref['rate_mean']:.1f}/{ref['rate_min']:.1f} / "
          f"{this['rate_mean']:.1f}/{this['rate_min']:.1f} Hz; p99 pose age "
          f"{ref['age_p99_ms']:.1f} / {this['age_p99_ms']:.1f} ms", flush=True)
    import messaging_floor
    floor, _ = messaging_floor.measure(8, 50.0, duration)
    print(f"{'  the messaging floor (no law, no plant)':42s} CPU per robot process {floor:.1f} % "
          f"(1/2 of {MAIN_REFERENCE}'s agent: {ref['agent_cpu_pct'] / 2:.1f} %)", flush=True)


def compare_main_job(workdir):
    """
    Run the main job's formation-launch line of MAIN_REFERENCE and of this tree, back to back.

    Print both wall times, their ratio and both verdicts (converged, t_conv, collisions).
    """
    reference = main_reference(workdir)
    got = {}
    for tree, path in (('main reference', reference), ('this', ROOT)):
        out = folder(workdir, tree, 'main job')
        out.mkdir()
        wall = timed(tree, path, 'launch', [*MAIN_JOB[tree], '--out', str(out / 'run')], out,
                     None)[0]
        summary = json.loads((out / 'run' / 'summary.json').read_text())
        got[tree] = wall, (f"converged {summary['converged']}, t_conv {summary['t_conv']:.2f} "
                           f"s, collisions {summary['collisions']}")
    (ref, ref_verdict), (this, verdict) = got['main reference'], got['this']
    print(f"{'the main job (' + MAIN_REFERENCE + ' / this)':42s} {ref:8.2f} s {this:8.2f} s   "
          f'x{ref / this:5.2f}   {ref_verdict} / {verdict}', flush=True)


def folder(workdir, tree, name):
    """Return the output folder of one run: the tree and the run's name, alphanumerics only."""
    return pathlib.Path(workdir) / ''.join(c if c.isalnum() else '_' for c in f'{tree} {name}')


def same_tallies(workdir, name):
    """Whether both sweeps' seeds.csv agree on every seed's convergence and collisions."""
    rows = {}
    for tree in ('reference', 'this'):
        with open(folder(workdir, tree, name) / 'seeds.csv', encoding='utf-8') as fh:
            rows[tree] = [(r['seed'], r['converged'], r['collisions']) for r in csv.DictReader(fh)]
    return rows['reference'] == rows['this']


def compare_sweeps(trees, seeds, workdir):
    """
    Run the seed sweep in each tree; print the pair and whether they tally alike.

    60 s runs, --quick too: the tallies compare which seeds converge, and after 10 s the
    two laws have converged different seeds.
    """
    name = f'sweep {seeds}, --jobs 2, 60 s'
    compare(name, trees, 'sim', ['--controller', 'pose', '--seeds', seeds, '--jobs', '2',
                                 '--no-figures', '--duration', '60'], workdir)
    print(f'the sweeps agree seed by seed (converged, collisions): '
          f'{same_tallies(workdir, name)}', flush=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument('--quick', action='store_true',
                   help='a 10 s paper run, a 10-seed sweep, no 60 s N = 1000 memory run')
    p.add_argument('--agents-only', action='store_true',
                   help="only the main job's layout: CPU per agent process, rate, pose age, "
                        'and the messaging floor')
    p.add_argument('--sweep-only', action='store_true',
                   help='only the seed sweep and whether both trees tally it alike')
    p.add_argument('--main-job-only', action='store_true',
                   help=f'only the main job, against {MAIN_REFERENCE}: wall time and verdict')
    args = p.parse_args(argv)
    duration, seeds = ('10', '0:10') if args.quick else ('60', '0:100')
    big = ['--num-robots', '1000', '--init-radius', '11.2', '--formation-radius', '625']
    with tempfile.TemporaryDirectory() as tmp:
        if args.agents_only or args.main_job_only:     # against MAIN_REFERENCE alone
            print(f'{MAIN_REFERENCE} / this checkout, side by side:', flush=True)
            if args.agents_only:
                compare_agents(20.0 if args.quick else 30.0, tmp)
            else:
                compare_main_job(tmp)
            return 0
        reference = pathlib.Path(tmp) / 'reference'
        reference.mkdir()
        export_reference(reference)
        trees = {'reference': reference, 'this': ROOT}
        print(f'reference {REFERENCE} / this checkout, side by side:', flush=True)
        if args.sweep_only:
            compare_sweeps(trees, seeds, tmp)
            return 0
        for command in ('sim', 'agent', 'launch'):
            compare(f'{command} --help', trees, command, ['--help'], tmp, timeout=10.0)
        compare_with_floor(f'paper scenario, {duration} s, figures', trees,
                           ['--controller', 'pose', '--seed', '1', '--duration', duration], tmp)
        compare_with_floor('N = 1000, 10 s', trees, [*big, '--duration', '10'], tmp)
        if not args.quick:
            compare('N = 1000, 60 s (peak memory)', trees, 'sim',
                    [*big, '--duration', '60', '--no-figures'], tmp)
        compare_sweeps(trees, seeds, tmp)
        compare_agents(20.0 if args.quick else 30.0, tmp)
        compare_main_job(tmp)
    return 0


if __name__ == '__main__':
    sys.exit(main())
