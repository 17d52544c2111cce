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

"""The supervisor's liveness watch: who is lost, and when, on its clock."""
from formation_control.ros.supervisor.liveness import Liveness
import numpy as np


def watch_every(live, t0, t1, step=0.1):
    """Watch at t0, t0 + step, ... up to t1; return every change with its time."""
    changes, k = [], 0
    while t0 + k * step <= t1 + 1e-9:
        now = t0 + k * step
        changes += [(round(now, 3), *c) for c in live.watch(now)]
        k += 1
    return changes


def test_a_clock_that_jumps_before_the_start_loses_no_one():
    """Poses heard at t = 0 before /clock, the sim clock then at 40 s: no lost, no back."""
    live = Liveness(2, 0.5)
    live.heard(0, 0.0)
    live.heard(1, 0.0)
    assert live.watch(40.0) == []          # before the start: no one is judged
    live.start(40.0)
    live.heard(0, 40.0)
    assert live.watch(40.05) == []         # the first watch judges no one
    live.heard(1, 40.1)
    assert watch_every(live, 40.1, 40.4) == []


def test_a_silent_robot_is_lost_after_lost_after_and_back_when_heard():
    """Both fall silent at 0.3 s: lost at the first watch past 0.75 s; robot 1 comes back."""
    live = Liveness(2, 0.45)
    live.start(0.0)
    for t in (0.0, 0.1, 0.2, 0.3):
        live.heard(0, t)
        live.heard(1, t)
    assert watch_every(live, 0.0, 0.8) == [(0.8, 0, 'lost'), (0.8, 1, 'lost')]
    live.heard(1, 0.85)
    assert live.watch(0.9, run_time=0.4) == [(1, 'back')]
    assert live.lost == {0}
    # the summary's lost_events: each change at the run time it was watched at
    assert live.events == [[0.8, 0, 'lost'], [0.8, 1, 'lost'], [0.4, 1, 'back']]


def test_a_robot_never_heard_is_lost_lost_after_past_the_start():
    """Robot 1 never speaks: lost once lost_after has passed since the start."""
    live = Liveness(2, 0.45)
    live.start(10.0)
    changes = []
    for k in range(8):
        live.heard(0, 10.0 + 0.1 * k)
        changes += [(k, *c) for c in live.watch(10.0 + 0.1 * k)]
    assert changes == [(5, 1, 'lost')]


def test_a_stalled_watch_judges_no_one_and_counts_from_the_stall_end():
    """A watch 2 s late (the supervisor stalled, the queued poses not yet taken in)."""
    live = Liveness(1, 0.45)
    live.start(0.0)
    live.heard(0, 0.0)
    assert live.watch(0.1) == []
    assert live.watch(2.1) == []           # late: no judgement
    assert live.watch(2.2) == []           # silence counted from 2.1
    assert live.watch(2.7) == []           # 0.6 s after the last watch: a stall again
    assert watch_every(live, 2.8, 3.3) == [(3.2, 0, 'lost')]


def test_the_robots_lost_or_back_lately_are_silent_since():
    live = Liveness(3, 0.45)
    live.start(0.0)
    for t in np.arange(0.0, 3.01, 0.1):
        live.heard(0, t)
        if t < 0.5 or t > 2.0:
            live.heard(1, t)
        if t < 1.5:
            live.heard(2, t)
        live.watch(t)
    assert live.lost == {2}
    assert live.silent_since(1.0) == {1, 2}         # robot 1 lost at ~1.0 s, back at ~2.1 s
    assert live.silent_since(2.5) == {2}


class _Graph:
    """A node's stand-in: publishers counted per topic, errors logged, publishers made."""

    def __init__(self, publishers):
        self.publishers, self.errors = publishers, []

    def create_publisher(self, *_):
        return None

    def count_publishers(self, topic):
        return self.publishers.get(topic, 1)

    def get_logger(self):
        return self

    def error(self, line):
        self.errors.append(line)


def test_a_restarted_agent_beside_its_dead_publisher_is_no_duplicate():
    """Robots 1 and 2 each have two pose publishers; robot 1 came back lately: only 2 counts."""
    from formation_control.ros.supervisor.status_report import StatusReport
    graph = _Graph({'/robot_1/pose': 2, '/robot_2/pose': 2})
    report = StatusReport(graph, None, 10.0)
    report.find_duplicates(3, returned={1})
    report.find_duplicates(3, returned={1})
    assert report.duplicates == {2}
    assert graph.errors == ['two publishers on /robot_2/pose: duplicate robot_id 2']
