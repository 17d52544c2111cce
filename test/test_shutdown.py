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
A stop loses no record.

Signals to a whole process group (what a terminal's Ctrl-C does) at seeded random moments
of a run, through formation-launch and through the processes a launch file starts, and a
supervisor killed outright. benchmarks/stop_signals.py runs the same with 20 + 20 signals.
"""
import json
import os
import random
import shlex
import signal
import subprocess
import sys
import time

import executables
from formation_control.ros.launching.team_layout import START_PREFIX
import pytest
from ros_harness import processes_in_domain
import run_folder

pytestmark = pytest.mark.ros     # real ROS 2 processes

LAUNCH = executables.find('formation-launch')


def launch_in_own_group(out, env):
    """
    Start formation-launch (3 robots, 40 s) in its own process group, as a terminal would.

    Waits for its first line: the run folder exists from then on.
    """
    proc = subprocess.Popen([LAUNCH, '--num-robots', '3', '--duration', '40', '--out', str(out)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    line = proc.stdout.readline()
    assert line.startswith('formation-launch:'), line
    return proc


def started_for(out, seconds):
    """Whether the run in ``out`` sent its goals at least ``seconds`` ago (status.json)."""
    try:
        status = json.loads((out / 'status.json').read_text())
    except (OSError, ValueError):
        return False
    return status['started'] and status['t'] >= seconds


@pytest.mark.parametrize('sig, seed', [(signal.SIGINT, 1), (signal.SIGTERM, 2)])
def test_a_signal_to_the_launchers_process_group_loses_no_record(tmp_path, ros_env, sig, seed):
    """
    A signal to the launcher's process group loses no record.

    The signal reaches the launcher and every child at once, at a random moment from the
    start to mid-run; every run folder is complete and clean.
    """
    delay = random.Random(seed).uniform(0.5, 12.0)
    out = tmp_path / 'run'
    proc = launch_in_own_group(out, ros_env)
    try:
        time.sleep(delay)
        os.killpg(proc.pid, sig)
        text, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0, text
    assert run_folder.check(out, [text]) == [], (delay, text)
    assert json.loads((out / 'summary.json').read_text())['end'] == f'stopped by {sig.name}'
    assert processes_in_domain(ros_env['ROS_DOMAIN_ID']) == {}


def test_a_signal_to_the_process_group_of_a_launch_files_nodes_loses_no_record(
        tmp_path, ros_env):
    """
    SIGINT to the process group of a launch file's nodes loses no record.

    The supervisor and two agents as `ros2 launch` starts them (the installed node
    executables, one process group): SIGINT to the group mid-run.
    """
    out = tmp_path / 'run'
    commands = node_commands(out, 2, 60.0)
    procs = []
    try:
        for argv in commands:
            procs.append(subprocess.Popen(
                [executables.command(argv[0]), *argv[1:]], env=ros_env, stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT, text=True,
                process_group=procs[0].pid if procs else 0))
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (out / 'status.json').exists():
            time.sleep(0.1)
        time.sleep(random.Random(3).uniform(2.0, 8.0))
        os.killpg(procs[0].pid, signal.SIGINT)
        outputs = [p.communicate(timeout=90)[0] for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    for argv, p, text in zip(commands, procs, outputs):
        if p.returncode != 0:       # pytest prints the captured output whole, stacks included
            print(f'--- {argv[0]} {argv[3]} exited {p.returncode}:', text, sep='\n')
    assert [p.returncode for p in procs] == [0, 0, 0]
    assert run_folder.check(out, outputs) == [], outputs
    assert_verdict_then_figures(outputs[0], 'stopped by SIGINT')


def assert_verdict_then_figures(log, end):
    """Check the supervisor's log: the verdict (it begins with ``end``), the bag, the figures."""
    lines = log.strip().splitlines()
    verdicts = [k for k, line in enumerate(lines) if f']: {end}: converged ' in line]
    assert len(verdicts) == 1, log
    after = [line.split(']: ')[-1] for line in lines[verdicts[0] + 1:]
             if not line.split(']: ')[-1].startswith('still ')]     # every 5 s, if it lasts
    assert after[0] == 'closing the bag (merging its parts)', log
    assert after[1].startswith('bag closed in '), log
    assert after[2] == 'drawing the figures', log
    assert after[-1].startswith('figures written in '), log


def node_commands(out, n, duration):
    """Return the supervisor's and ``n`` agents' command lines, as `ros2 launch` has them."""
    common = ['-p', f'num_robots:={n}', '-p', f'duration:={duration}']
    commands = [['formation-supervisor', '--ros-args', '-r', '__node:=supervisor', *common,
                 '-p', f'out_dir:={out}']]
    return commands + [['formation-agent', '--ros-args', '-r', f'__ns:=/robot_{i}', *common,
                        '-p', f'robot_id:={i}'] for i in range(n)]


def test_the_supervisor_exits_with_its_verdict_before_it_draws(tmp_path, ros_env):
    """
    A run too short to converge: the supervisor says so, then draws, then exits 1.

    What `ros2 launch` passes on as its own exit status (launch/formation.launch.py).
    """
    out = tmp_path / 'run'
    procs = [subprocess.Popen([executables.command(argv[0]), *argv[1:]], env=ros_env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
             for argv in node_commands(out, 2, 2.0)]
    try:
        text, _ = procs[0].communicate(timeout=120)
    finally:
        for p in procs:
            p.send_signal(signal.SIGINT)
        for p in procs:
            p.communicate(timeout=60)
    assert procs[0].returncode == 1, text
    assert_verdict_then_figures(text, 'completed')
    assert not json.loads((out / 'summary.json').read_text())['converged']
    assert (out / 'fig2_trajectories.png').exists()


# Runs an entry point of formation_control.ros.entry_points with a SIGINT sent to itself as it
# begins
# to import the module named first on its command line.
STOP_WHILE_IMPORTING = """
import os, signal, sys


class StopAt:
    def __init__(self, name):
        self.name = name

    def find_spec(self, fullname, path=None, target=None):
        if fullname == self.name:
            sys.meta_path.remove(self)
            print('SIGINT while importing', fullname, file=sys.stderr, flush=True)
            os.kill(os.getpid(), signal.SIGINT)


sys.meta_path.insert(0, StopAt(sys.argv.pop(1)))
entry = sys.argv.pop(1)
cli = __import__('formation_control.ros.entry_points', fromlist=[entry])
sys.exit(getattr(cli, entry)())
"""


@pytest.mark.parametrize('module', ['argparse', 'numpy', 'rclpy'])
@pytest.mark.parametrize('entry, args', [
    ('supervisor', []), ('agent', ['-p', 'robot_id:=1']), ('agent_group', [])])
def test_a_stop_while_a_node_starts_is_clean(tmp_path, ros_env, module, entry, args):
    """
    A Ctrl-C while an executable still imports (argparse, numpy, rclpy) is a clean stop.

    No traceback and exit status 0; the supervisor still leaves its run folder:
    summary.json (started: false) and a readable bag.
    """
    out = tmp_path / 'run'
    argv = ['--robots', '0:2'] if entry == 'agent_group' else []
    argv += ['--ros-args', '-p', 'num_robots:=2', *args, '-p', f'out_dir:={out}']
    if entry != 'supervisor':
        argv = argv[:-2]
    r = subprocess.run([sys.executable, '-c', STOP_WHILE_IMPORTING, module, entry, *argv],
                       env=ros_env, capture_output=True, text=True, timeout=120)
    text = r.stdout + r.stderr
    assert f'SIGINT while importing {module}' in text       # the stop came at that import
    assert r.returncode == 0 and 'Traceback' not in text, text
    if entry == 'supervisor':
        summary = json.loads((out / 'summary.json').read_text())
        assert summary['started'] is False and summary['end'] == 'stopped by SIGINT'
        run_folder.bag_messages(out / 'bag')


def ignores_sigint(pid):
    """Whether process ``pid`` ignores SIGINT (its SigIgn mask in /proc), False once gone."""
    try:
        with open(f'/proc/{pid}/status', encoding='ascii') as fh:
            mask = next(line for line in fh if line.startswith('SigIgn:')).split()[1]
    except (OSError, StopIteration):
        return False
    return bool(int(mask, 16) & (1 << (signal.SIGINT - 1)))


def test_the_launch_files_prefix_drops_a_ctrl_c_in_pythons_start_up(tmp_path, ros_env):
    """
    A node started as the launch file starts it drops an early SIGINT; SIGTERM stops it.

    Through team_layout.START_PREFIX: a SIGINT that comes before the node's handler is in
    is dropped, with no traceback; launch's SIGTERM then stops it cleanly.

    The SIGINT goes the moment the shell's trap is in, while Python is still starting.
    """
    out = tmp_path / 'run'
    argv = [*shlex.split(START_PREFIX), executables.command('formation-supervisor'),
            '--ros-args', '-p', 'num_robots:=2', '-p', f'out_dir:={out}']
    proc = subprocess.Popen(argv, env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        deadline = time.monotonic() + 10
        while not ignores_sigint(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.001)
        proc.send_signal(signal.SIGINT)
        deadline = time.monotonic() + 60
        while not (out / 'status.json').exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert proc.poll() is None                      # the SIGINT was dropped
        proc.send_signal(signal.SIGTERM)                # launch's next step
        text, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0 and 'Traceback' not in text, text
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['end'] == 'stopped by SIGTERM' and summary['started'] is False


def test_a_killed_supervisor_leaves_the_launcher_to_complete_its_records(tmp_path, ros_env):
    """
    A killed supervisor leaves the launcher to complete its records.

    SIGKILL of the supervisor alone: the launcher merges the bag's complete parts (it ends at
    most one 2 s part before the kill), writes summary.json from the CSVs, marked as such,
    says so, and exits 1.
    """
    out = tmp_path / 'run'
    proc = launch_in_own_group(out, ros_env)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not started_for(out, 3.0):
            time.sleep(0.1)
        sup = [pid for pid, (argv, _) in processes_in_domain(ros_env['ROS_DOMAIN_ID']).items()
               if 'formation_control.ros.supervisor.supervisor_node' in argv]
        assert len(sup) == 1
        os.kill(sup[0], signal.SIGKILL)
        killed_ns = time.time_ns()
        text, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 1, text
    assert 'bag rebuilt from its complete parts' in text and 'written from the CSVs' in text
    assert 'the supervisor exited with status -9' in text
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['written_by'].startswith('formation-launch') and summary['started']
    problems = [p for p in run_folder.check(out, [text]) if not p.startswith('supervisor.log')]
    assert problems == [], text
    messages, _ = run_folder.bag_messages(out / 'bag')
    last = max(t for topic in messages.values() for t, _ in topic)
    assert killed_ns - last < 2.5e9
    assert processes_in_domain(ros_env['ROS_DOMAIN_ID']) == {}
