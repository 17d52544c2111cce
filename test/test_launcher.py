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

"""formation-launch's process team, without ROS: a stop while it starts a child."""
import subprocess
import sys

# In a fresh interpreter, single-threaded as formation-launch is: a process-directed signal
# there goes to the main thread (in pytest's process, threads left by earlier tests may
# take it, and the handler then runs at another moment).
STOP_MID_START = """
import os, signal, subprocess, sys, tempfile
from formation_control.ros import launcher
started, real_popen = [], subprocess.Popen


def popen(argv, **kwargs):
    child = real_popen(['true'])
    started.append(argv)
    os.kill(os.getpid(), signal.SIGINT)          # the Ctrl-C, the child already forked
    return child


launcher.subprocess.Popen = popen
signal.signal(signal.SIGINT, launcher._raise_interrupted)
team = launcher.Team(dict(os.environ), tempfile.mkdtemp())
try:
    team.start('agent_0', ['agent'])
    print('no stop')
except launcher.Interrupted:
    print('stopped', 'agent_0' in team.children)
team.stop()
print('reaped', team.children['agent_0'].returncode is not None)
"""


def test_a_stop_while_a_child_starts_finds_it_in_the_team():
    """SIGINT inside Popen (fork done, not yet returned): the child is the team's all the same."""
    r = subprocess.run([sys.executable, '-c', STOP_MID_START], capture_output=True, text=True,
                       timeout=60)
    assert r.stdout.split() == ['stopped', 'True', 'reaped', 'True'], r.stdout + r.stderr
