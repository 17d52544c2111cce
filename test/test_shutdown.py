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
import signal
import subprocess
import time

import executables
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
    common = ['-p', 'num_robots:=2', '-p', 'duration:=60.0']
    commands = [['formation-supervisor', '--ros-args', '-r', '__node:=supervisor', *common,
                 '-p', f'out_dir:={out}']]
    commands += [['formation-agent', '--ros-args', '-r', f'__ns:=/robot_{i}', *common,
                  '-p', f'robot_id:={i}'] for i in range(2)]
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
    assert 'stopped by SIGINT' in outputs[0].strip().splitlines()[-1]    # the verdict last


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
               if 'formation_control.ros.supervisor_node' in argv]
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
