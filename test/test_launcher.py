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
from formation_control.ros.launching import launcher, processes
started, real_popen = [], subprocess.Popen


def popen(argv, **kwargs):
    child = real_popen(['true'])
    started.append(argv)
    os.kill(os.getpid(), signal.SIGINT)          # the Ctrl-C, the child already forked
    return child


processes.subprocess.Popen = popen
signal.signal(signal.SIGINT, launcher._raise_interrupted)
team = processes.ProcessGroup(dict(os.environ), tempfile.mkdtemp())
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


def test_a_lockstep_run_slower_than_real_time_is_not_cut_while_it_advances():
    """
    The deadline: duration x slowdown + slack; in lockstep it moves on with the run's time.

    8 racecars on the bullet engine stepped at ~0.35x real time, and the run was cut as
    'timed out' at 69 s of its 90 (all docked since 26 s).
    """
    from formation_control.ros.launching.launcher import Deadline
    free = Deadline(90.0, 1.0, 120.0, lockstep=False, now=0.0)
    assert not free.passed(200.0, t=60.0) and free.passed(211.0, t=80.0)
    slow = Deadline(90.0, 1.0, 120.0, lockstep=True, now=0.0)
    for wall in range(0, 260, 10):                   # 0.35 s of run time per wall second
        assert not slow.passed(float(wall), t=0.35 * wall)
    assert not slow.passed(300.0, t=90.0)
    assert slow.passed(300.0 + 121.0, t=90.0)        # stood still for the slack: overran


class FakeTeam:
    """
    A ProcessGroup stand-in: its supervisor exits a few polls after the rest stopped.

    (It merges its bag and draws the figures meanwhile.) Or after 20 polls, stopped or not.
    """

    def __init__(self):
        self.children = {'supervisor': None, 'agent_0': None, 'agent_1': None, 'world': None}
        self.done, self.events, self.polls, self.stopped_at = set(), [], 0, None

    def dead(self):
        self.polls += 1
        if self.polls > min(20, (self.stopped_at or 20) + 3):
            self.done.add('supervisor')
        return dict.fromkeys(self.done, 0)

    def stop(self, names=None, grace=None, sig=None):
        self.events.append(('stop', tuple(names)))
        self.done.update(names)
        self.stopped_at = self.polls

    def start(self, name, argv):
        self.events.append(('start', name))


def test_once_the_verdict_is_out_the_team_stops_while_the_supervisor_ends(tmp_path):
    """Its bag and figures then have the machine; the stopped agents are not lost."""
    from formation_control.core import params
    from formation_control.ros.launching import launcher
    (tmp_path / 'summary.json').write_text('{"written_by": "supervisor"}')
    team = FakeTeam()
    reason, lost = launcher.supervise(team, str(tmp_path), params.validate({'duration': 5.0}),
                                      'params.yaml', {'agent_0': [0], 'agent_1': [1]}, True)
    assert (reason, lost) == ('finished', [])           # the world stopped, not failed
    assert team.events == [('stop', ('agent_0', 'agent_1', 'world'))]   # not restarted
