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
Stops at random moments, each run folder checked for lost records.

SIGINT and SIGTERM to the whole process group of a run (what a terminal's Ctrl-C does),
through formation-launch and through the processes a launch file starts, and SIGKILL of
the supervisor alone; each run folder checked as test_shutdown.py checks it
(test/run_folder.py: clean logs, a complete bag read by the mcap reader, summary.json,
whole CSV rows).

    python benchmarks/stop_signals.py --runs 20 --seed 0        # 20 SIGINT + 20 SIGTERM + ...
    python benchmarks/stop_signals.py --min-delay 0 --max-delay 2   # stops while starting

Prints one line per run and a table of the tallies (docs/reliability.md).
"""
import argparse
import json
import os
from pathlib import Path
import random
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', 'test'))
import run_folder  # noqa: E402, I100
from ros_harness import processes_in_domain  # noqa: E402, I100

from formation_control.ros.launching.ros_env import private_domain_env  # noqa: E402, I100
from formation_control.ros.launching.team_layout import START_PREFIX  # noqa: E402

LAUNCH = shutil.which('formation-launch')
EXIT_TIMEOUT = 180.0     # s a run gets from the signal to its exit
LAUNCH_GRACE = 5.0       # s launch waits before it escalates (SIGINT -> SIGTERM -> SIGKILL)


def launcher_run(out, env, sig, delay, robots, duration):
    """
    Run formation-launch in its own process group and stop it.

    ``sig`` goes to the group ``delay`` s after its first line, or SIGKILL to the supervisor
    alone. Returns (exit status, output, problems).
    """
    proc = subprocess.Popen([LAUNCH, '--num-robots', str(robots), '--duration', str(duration),
                             '--out', str(out)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    first = proc.stdout.readline()
    time.sleep(delay)
    if sig == signal.SIGKILL:
        pids = [pid for pid, (argv, _) in processes_in_domain(env['ROS_DOMAIN_ID']).items()
                if 'formation_control.ros.supervisor.supervisor_node' in argv]
        for pid in pids:
            os.kill(pid, signal.SIGKILL)
    else:
        os.killpg(proc.pid, sig)
    try:
        text = first + proc.communicate(timeout=EXIT_TIMEOUT)[0]
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        return -1, first, [f'no exit within {EXIT_TIMEOUT:g} s of the signal']
    problems = run_folder.check(out, [text])
    if sig == signal.SIGKILL:     # the killed supervisor's own log ends where it was killed
        problems = [p for p in problems if not p.startswith('supervisor.log')]
    return proc.returncode, text, problems


def nodes_run(out, env, sig, delay, robots, duration):
    """
    Run the supervisor and ``robots`` agents as the launch file starts them, and stop them.

    The installed node executables through the launch file's prefix (SIGINT and SIGTERM
    ignored until each node's handler is in), in one process group; ``sig`` to the group
    after ``delay`` s.
    """
    common = ['-p', f'num_robots:={robots}', '-p', f'duration:={float(duration)}']
    commands = [['formation-supervisor', '--ros-args', *common, '-p', f'out_dir:={out}']]
    commands += [['formation-agent', '--ros-args', '-r', f'__ns:=/robot_{i}', *common,
                  '-p', f'robot_id:={i}'] for i in range(robots)]
    procs = []
    for argv in commands:
        procs.append(subprocess.Popen([*shlex.split(START_PREFIX), shutil.which(argv[0]),
                                       *argv[1:]], env=env,
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                      text=True, process_group=procs[0].pid if procs else 0))
    time.sleep(delay)
    os.killpg(procs[0].pid, sig)
    escalated = escalate_as_launch_does(procs)
    try:
        texts = [p.communicate(timeout=EXIT_TIMEOUT)[0] for p in procs]
    except subprocess.TimeoutExpired:
        os.killpg(procs[0].pid, signal.SIGKILL)
        return -1, '', [f'no exit within {EXIT_TIMEOUT:g} s of the signal']
    status = max(abs(p.returncode) for p in procs)
    problems = run_folder.check(out, texts)
    return status, texts[0], problems + [f'needed {s}' for s in escalated if s == 'SIGKILL']


def escalate_as_launch_does(procs):
    """
    Send SIGTERM to the processes still running 5 s after the first signal, SIGKILL 5 s later.

    launch's own steps (sigterm_timeout, sigkill_timeout); return the signals it sent.
    """
    sent = []
    for follow_up in (signal.SIGTERM, signal.SIGKILL):
        deadline = time.monotonic() + LAUNCH_GRACE
        while any(p.poll() is None for p in procs) and time.monotonic() < deadline:
            time.sleep(0.05)
        alive = [p for p in procs if p.poll() is None]
        for p in alive:
            p.send_signal(follow_up)
        if alive:
            sent.append(follow_up.name)
    return sent


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--runs', type=int, default=20, help='runs per signal and path')
    p.add_argument('--seed', type=int, default=0, help='seed of the signal moments')
    p.add_argument('--robots', type=int, default=4)
    p.add_argument('--duration', type=float, default=30.0)
    p.add_argument('--min-delay', type=float, default=0.2,
                   help='signals come uniformly in this .. --max-delay seconds after the start '
                        '(formation-launch: after its first line; the nodes: after the last '
                        'one was spawned)')
    p.add_argument('--max-delay', type=float, default=20.0)
    args = p.parse_args()
    rng = random.Random(args.seed)
    cases = [('formation-launch', launcher_run, signal.SIGINT),
             ('formation-launch', launcher_run, signal.SIGTERM),
             ('launch-file nodes', nodes_run, signal.SIGINT),
             ('launch-file nodes', nodes_run, signal.SIGTERM),
             ('formation-launch, supervisor', launcher_run, signal.SIGKILL)]
    tally = {}
    work = Path(tempfile.mkdtemp(prefix='stop_signals_'))
    for k in range(args.runs):
        for path, run, sig in cases:
            delay = rng.uniform(args.min_delay, args.max_delay)
            env = private_domain_env()
            out = work / f'{path.split()[0]}_{sig.name}_{k}'
            status, text, problems = run(out, env, sig, delay, args.robots, args.duration)
            left = processes_in_domain(env['ROS_DOMAIN_ID'])
            summary = json.loads((out / 'summary.json').read_text()) \
                if (out / 'summary.json').exists() else {}
            expected = 1 if sig == signal.SIGKILL else 0
            ok = status == expected and not problems and not left
            row = tally.setdefault((path, sig.name), [0, 0])
            row[0] += ok
            row[1] += 1
            print(f'{path:30s} {sig.name:7s} at {delay:5.1f} s: exit {status}, '
                  f"{'clean' if ok else 'PROBLEMS'} (end: {summary.get('end')}, by "
                  f"{summary.get('written_by')})", flush=True)
            for line in problems + [f'left running: {pid}' for pid in left]:
                print(f'    {line}', flush=True)
            if ok:
                shutil.rmtree(out)
    print('\n| path | signal | clean runs |\n|---|---|---|')
    for (path, sig), (ok, n) in tally.items():
        print(f'| {path} | {sig} | {ok}/{n} |')
    print(f'(folders of runs with problems kept in {work})')


if __name__ == '__main__':
    main()
