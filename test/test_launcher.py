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
import os
import signal
import subprocess

from formation_control.ros import launcher
import pytest


def test_a_stop_while_a_child_starts_finds_it_in_the_team(tmp_path, monkeypatch):
    """SIGINT inside Popen (fork done, not yet returned): the child is the team's all the same."""
    started, real_popen = [], subprocess.Popen

    def popen(argv, **kwargs):
        child = real_popen(['true'])
        started.append(argv)
        os.kill(os.getpid(), signal.SIGINT)          # the Ctrl-C, the child already forked
        return child
    monkeypatch.setattr(launcher.subprocess, 'Popen', popen)
    old = signal.signal(signal.SIGINT, launcher._raise_interrupted)
    team = launcher.Team(dict(os.environ), str(tmp_path))
    try:
        with pytest.raises(launcher.Interrupted):
            team.start('agent_0', ['agent'])
    finally:
        signal.signal(signal.SIGINT, old)
    assert started and 'agent_0' in team.children
    team.stop()
    assert team.children['agent_0'].returncode is not None
