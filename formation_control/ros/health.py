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
Each node's health for /diagnostics, free of ROS: what is measured and the level it earns.

An agent reports each of its robots once a second (``diagnostic_msgs/DiagnosticStatus``,
name ``formation_control: robot_<i>``, hardware_id its namespace). Its level:

- ERROR: the robot's odometry (plant: external) is older than ``odom_timeout``, or the law
  gave it a non-finite input at the last tick;
- WARN: its control rate over the last report's window was below RATE_WARN (90 %) of
  ``rate_hz``, or a tick in that window came later than LATE_FACTOR (1.5) periods;
- OK otherwise.

The supervisor reports the run: ERROR with a collision, a robot lost or two robots on one
id; WARN while it waits for the team past ``start_timeout``; OK otherwise.
"""
import math

OK, WARN, ERROR = 0, 1, 2
RATE_WARN = 0.9       # a control rate below this share of rate_hz earns WARN
LATE_FACTOR = 1.5     # a tick more than this many periods after the last one is late


class TickWindow:
    """Control ticks (times in seconds on the node's clock) counted between two reports."""

    def __init__(self, period):
        self.period = period
        self.ticks, self.late, self.late_total = 0, 0, 0
        self.last = None
        self.since = None        # the window's start: the last report (None: none yet)

    def tick(self, now):
        if self.last is not None and now - self.last > LATE_FACTOR * self.period:
            self.late += 1
            self.late_total += 1
        self.last = now
        self.ticks += 1

    def close(self, now):
        """
        Return (rate [Hz], late ticks) of the window that ends at ``now``; open the next.

        The rate is the ticks since the last report over the time since it; None at the
        first report, which only opens the first window.
        """
        rate = None if self.since is None or now <= self.since else \
            self.ticks / (now - self.since)
        late = self.late
        self.ticks, self.late, self.since = 0, 0, now
        return rate, late


def agent_level(rate, rate_hz, late, odom_age, odom_timeout, nonfinite):
    """
    Return (level, message) of one robot's agent.

    ``rate``: ticks per second in the window (None: the first); ``late``: late ticks in it;
    ``odom_age``: seconds since its odometry (None: an internal plant); ``nonfinite``: its
    last input was not finite.
    """
    if odom_age is not None and odom_age > odom_timeout:
        heard = 'never' if math.isinf(odom_age) else f'{odom_age:.2f} s ago'
        return ERROR, f'no odometry within odom_timeout ({odom_timeout:g} s): last {heard}'
    if nonfinite:
        return ERROR, 'the law gave a non-finite input: holding still'
    if rate is None:
        return OK, 'measuring the control rate'
    if rate < RATE_WARN * rate_hz:
        return WARN, (f'control rate {rate:.1f} Hz, below {RATE_WARN:.0%} of rate_hz '
                      f'({rate_hz:g} Hz)')
    if late:
        return WARN, f'{late} tick(s) later than {LATE_FACTOR:g} periods in the last report'
    return OK, f'control rate {rate:.1f} Hz'


def supervisor_level(status, waited, start_timeout):
    """
    Return (level, message) of the supervisor from its status (SupervisorNode.status).

    ``waited``: seconds since it was created, to tell a slow start.
    """
    if status['collisions'] or status['lost'] or status['duplicate_ids']:
        return ERROR, (f"collisions {status['collisions']}, lost robots {status['lost']}, "
                       f"duplicate ids {status['duplicate_ids']}")
    if not status['started']:
        if waited > start_timeout:
            return WARN, f'waiting for the team past start_timeout ({start_timeout:g} s)'
        return OK, 'waiting for every agent to hear every other'
    state = 'finished' if status['finished'] else 'running'
    return OK, (f"{state}, t = {status['t']:.1f} s, at goal {status['converged_robots']}/"
                f"{status['num_robots']}")


def _text(value, unit_format='{:.3f}'):
    return 'n/a' if value is None else unit_format.format(value)


def agent_values(rate, late, late_total, odom_age, sensed_ages, peers_heard, mode, cuts):
    """
    Return the [(key, value)] an agent reports for one robot.

    ``sensed_ages``: the ages [s] of the neighbour poses it sensed at the last tick;
    ``mode``: the law's mode name (or 'n/a'); ``cuts``: the safety filter's cuts so far.
    """
    oldest = max(sensed_ages) if len(sensed_ages) else None
    return [('control rate [Hz]', _text(rate, '{:.1f}')),
            ('late ticks, last report', str(late)), ('late ticks, run', str(late_total)),
            ('odometry age [s]', _text(odom_age)),
            ('neighbours sensed', str(len(sensed_ages))),
            ('oldest neighbour pose [s]', _text(oldest)),
            ('peers heard', str(peers_heard)), ('mode', mode),
            ('safety filter cuts', str(cuts))]
