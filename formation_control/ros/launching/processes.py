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
The launcher's child processes: their command lines, started and stopped together.

Every child gets SIGTERM when the launcher dies (Linux prctl) and the stop signals blocked
until it installs its own handler; each writes its log under the run folder's logs/.
"""
import ctypes
import json
import os
import signal
import subprocess
import sys
import time

import yaml

from ..stop_request import STOP_SIGNALS

PR_SET_PDEATHSIG = 1
STOP_GRACE = 5.0      # seconds an agent process gets between SIGINT and SIGKILL


def ros_params_file(path, values, sim_time=False):
    """Write ``values`` as a ROS 2 parameter file for every node (/**), on sim time or not."""
    clean = {k: v for k, v in values.items() if not (isinstance(v, list) and not v)}
    if sim_time:
        clean['use_sim_time'] = True
    with open(path, 'w', encoding='utf-8') as fh:
        yaml.safe_dump({'/**': {'ros__parameters': clean}}, fh, sort_keys=False)


def supervisor_command(params_file, folder):
    return [sys.executable, '-m', 'formation_control.ros.supervisor.supervisor_node', '--ros-args',
            '-r', '__node:=supervisor', '--params-file', params_file, '-p', f'out_dir:={folder}']


def world_command(params_file, world):
    """Return the command of the world node (owning /clock) with its parameters ``world``."""
    return [sys.executable, '-m', 'formation_control.ros.world_node', '--ros-args',
            '-r', '__node:=world', '--params-file', params_file, '-p', 'publish_clock:=true',
            *(arg for name, value in world.items() for arg in ('-p', f'{name}:={value!r}'))]


def intruder_command(params_file):
    """Return the command of the intruder node, /intruder_0 (the params file has its path)."""
    from ..wire import intruder_namespace  # rclpy: not for --help
    return [sys.executable, '-m', 'formation_control.ros.intruder_node', '--ros-args',
            '-r', f'__ns:={intruder_namespace(0)}', '--params-file', params_file]


def agent_command(params_file, folder, ids, poses):
    """One agent process for one robot, or an agent group (one executor) for several."""
    from ..wire import robot_namespace  # rclpy: not for --help
    if len(ids) == 1:
        return [sys.executable, '-m', 'formation_control.ros.agent.agent_node', '--ros-args',
                '-r', f'__ns:={robot_namespace(ids[0])}', '--params-file', params_file,
                '-p', f'robot_id:={ids[0]}',
                '-p', 'initial_pose:=[' + ','.join(repr(float(v)) for v in poses[0]) + ']']
    pose_file = os.path.join(folder, f'poses_{ids[0]}_{ids[-1]}.json')
    with open(pose_file, 'w', encoding='utf-8') as fh:
        json.dump({str(i): [float(v) for v in p] for i, p in zip(ids, poses)}, fh)
    return [sys.executable, '-m', 'formation_control.ros.agent.agent_group', '--robots',
            f'{ids[0]}:{ids[-1] + 1}', '--poses', pose_file, '--ros-args',
            '--params-file', params_file]


def _child_setup():
    """
    Prepare the child, before exec.

    SIGTERM when the launcher dies, even by SIGKILL (Linux prctl); the stop signals blocked
    until the child installs its handler (stop_request), so that a Ctrl-C during its start-up
    waits for it instead of a traceback.
    """
    ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)


class ProcessGroup:
    """The child processes, started and stopped together."""

    def __init__(self, env, log_dir):
        self.env, self.log_dir = env, log_dir
        self.children = {}

    def start(self, name, argv):
        """
        Start the child ``name``; a stop signal meanwhile comes once it is a child of the team.

        (An exception from the signal handler inside Popen would leave a started process
        untracked, running on after the launcher.)
        """
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        try:
            with open(os.path.join(self.log_dir, f'{name}.log'), 'a', encoding='utf-8') as log:
                self.children[name] = subprocess.Popen(argv, env=self.env, stdout=log,
                                                       stderr=subprocess.STDOUT,
                                                       stdin=subprocess.DEVNULL,
                                                       preexec_fn=_child_setup)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)

    def dead(self):
        return {n: p.returncode for n, p in self.children.items() if p.poll() is not None}

    def stop(self, names=None, grace=STOP_GRACE, sig=signal.SIGINT):
        """``sig``, then SIGKILL after ``grace`` seconds; waits for all of them."""
        procs = [p for n, p in self.children.items() if names is None or n in names]
        for p in procs:
            if p.poll() is None:
                p.send_signal(sig)
        deadline = time.monotonic() + grace
        for p in procs:
            try:
                p.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
