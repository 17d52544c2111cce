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

"""The health reports' measures and levels (formation_control.ros.health), free of ROS."""
from formation_control.ros import health
import pytest


def ticks(window, times):
    for t in times:
        window.tick(t)


def test_the_tick_window_measures_the_rate_and_the_late_ticks():
    w = health.TickWindow(0.02)
    ticks(w, [0.02 * k for k in range(10)])
    assert w.close(0.2) == (None, 0)               # the first report opens the first window
    ticks(w, [0.2 + 0.02 * k for k in range(50)])      # 50 ticks in 1 s
    rate, late = w.close(1.2)
    assert rate == pytest.approx(50.0) and late == 0
    ticks(w, [1.25, 1.30, 1.40])                   # gaps of 3.5, 2.5 and 5 periods
    assert w.close(2.2) == (pytest.approx(3.0), 3)
    assert w.late_total == 3


def test_a_gap_of_exactly_the_late_factor_is_not_late():
    w = health.TickWindow(0.1)
    ticks(w, [0.0, 0.15, 0.35])                    # 1.5 periods: not late; 2 periods: late
    assert w.close(0.4)[1] == 1


@pytest.mark.parametrize('rate, late, odom_age, nonfinite, level, needle', [
    (50.0, 0, None, False, health.OK, 'control rate 50.0 Hz'),
    (None, 0, None, False, health.OK, 'measuring'),
    (45.0, 0, None, False, health.OK, 'control rate 45.0 Hz'),        # 90 %: still OK
    (44.9, 0, None, False, health.WARN, 'below 90% of rate_hz (50 Hz)'),
    (50.0, 2, None, False, health.WARN, '2 tick(s) later than 1.5 periods'),
    (50.0, 0, 0.5, False, health.OK, 'control rate'),                   # odom_timeout: OK
    (50.0, 0, 0.51, False, health.ERROR, 'no odometry within odom_timeout (0.5 s): last 0.51'),
    (50.0, 0, float('inf'), False, health.ERROR, 'last never'),
    (50.0, 0, None, True, health.ERROR, 'non-finite input'),
])
def test_an_agents_level(rate, late, odom_age, nonfinite, level, needle):
    got, message = health.agent_level(rate, 50.0, late, odom_age, 0.5, nonfinite)
    assert got == level and needle in message


STATUS = {'t': 3.0, 'started': True, 'converged_robots': 2, 'num_robots': 4,
          'collisions': 0, 'lost': [], 'duplicate_ids': [], 'finished': False}


@pytest.mark.parametrize('change, waited, level, needle', [
    ({}, 1.0, health.OK, 'running, t = 3.0 s, at goal 2/4'),
    ({'finished': True}, 1.0, health.OK, 'finished'),
    ({'collisions': 1}, 1.0, health.ERROR, 'collisions 1'),
    ({'lost': [2]}, 1.0, health.ERROR, 'lost robots [2]'),
    ({'duplicate_ids': [1]}, 1.0, health.ERROR, 'duplicate ids [1]'),
    ({'started': False}, 29.0, health.OK, 'waiting for every agent'),
    ({'started': False}, 31.0, health.WARN, 'past start_timeout (30 s)'),
])
def test_the_supervisors_level(change, waited, level, needle):
    got, message = health.supervisor_level({**STATUS, **change}, waited, 30.0)
    assert got == level and needle in message


def test_an_agent_reports_every_measure():
    values = dict(health.agent_values(49.96, 1, 4, None, [0.02, 0.07], 7, 'DOCK', 12))
    assert values == {'control rate [Hz]': '50.0', 'late ticks, last report': '1',
                      'late ticks, run': '4', 'odometry age [s]': 'n/a',
                      'neighbours sensed': '2', 'oldest neighbour pose [s]': '0.070',
                      'peers heard': '7', 'mode': 'DOCK', 'safety filter cuts': '12'}
