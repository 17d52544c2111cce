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
What a process's agents say: their logs, telemetry and /diagnostics, robot by robot.

Each through its own node: a plan line when the docking plan changes, every mode switch,
an input that turned non-finite; the telemetry of each sample (wire.TELEMETRY); each
robot's health every DIAGNOSTICS_PERIOD (levels and values: health.py).
"""
import time

import numpy as np

from .. import health
from ..wire import telemetry_values
from ...controllers.pose.modes import MODES


class TeamReports:
    """
    The reports of ``agents`` (AgentNode) on ``loop`` (their ControlLoop).

    ``ticks`` (health.TickWindow) times the control ticks; ``sensed`` and ``heard`` are the
    last sample's neighbours and how many robots each agent hears.
    """

    def __init__(self, agents, loop):
        self.agents, self.loop, self.cfg = agents, loop, loop.cfg
        self.plans = [''] * len(agents)
        self.yields = np.zeros(len(agents))
        self.was_nonfinite = np.zeros(len(agents), dtype=bool)
        self.ticks = health.TickWindow(self.cfg.period)
        self.sensed, self.heard = None, np.zeros(len(agents), dtype=int)
        self.telemetry_due = np.full(len(agents), -np.inf)       # clock time [s]

    def log_plans(self):
        """Log each robot's plan (law.plan) where it changed."""
        for k, agent in enumerate(self.agents):
            plan = self.loop.law.plan(k) if self.loop.has_goal[k] else ''
            if plan and plan != self.plans[k]:
                agent.get_logger().info(plan)
            self.plans[k] = plan

    def after_control(self, ids, row):
        """Log what the last control step did: inputs turned non-finite, mode switches."""
        started = self.loop.nonfinite & ~self.was_nonfinite
        for k in np.flatnonzero(started):
            self.agents[k].get_logger().error(
                f'robot {ids[k]}: the law gave a non-finite input (a neighbour at the same '
                'position, or two equal goals?): holding still until it is finite again')
        self.was_nonfinite = self.loop.nonfinite.copy()
        law = self.loop.law
        for when, rid, old, new in law.events:
            k = row[rid]
            if self.loop.has_goal[k]:
                self.agents[k].get_logger().info(f't = {when:.2f} s: mode {old} -> {new}')
                self.yields[k] += new == 'YIELD'
        law.events.clear()

    def telemetry(self, t, poses, u, current, now):
        """
        Publish the telemetry of the robots ``current`` due at clock time ``now`` [s].

        At run time ``t``, inputs ``u``; each robot's next is due 1 / telemetry_rate_hz
        later (less half a control period, so that a rate that divides the control rate
        keeps its ticks), and at once if the clock went back.
        """
        every = 1.0 / self.cfg.telemetry_rate_hz
        # due, or the clock went back (a simulation restarted its /clock)
        due = current & ((now >= self.telemetry_due) | (now < self.telemetry_due - every))
        self.telemetry_due = np.where(due, now + every - 0.5 * self.cfg.period,
                                      self.telemetry_due)
        mode, phi, sent = self.loop.law.mode, self.loop.steering, time.time()
        for k in np.flatnonzero(due):
            x, y, theta = poses[k]
            self.agents[k].publish_telemetry(telemetry_values({
                't': t, 'x': x, 'y': y, 'theta': theta, 'pose_time': now, 'phi': phi[k],
                'v': u[k, 0], 'omega': u[k, 1], 'peers_heard': self.heard[k], 'send_time': sent,
                'mode': -1 if mode is None else mode[k], 'yields': self.yields[k]}))

    def health(self, now, odometry_ages):
        """Publish each robot's health at ``now`` (a Time); ``odometry_ages`` (K,) or None."""
        rate, late = self.ticks.close(now.nanoseconds * 1e-9)
        mode = self.loop.law.mode
        for k, agent in enumerate(self.agents):
            odom = None if odometry_ages is None else float(odometry_ages[k])
            sensed = [] if self.sensed is None else \
                self.sensed.age[k][self.sensed.mask[k]].tolist()
            level, message = health.agent_level(rate, self.cfg.rate_hz, late, odom,
                                                self.cfg.odom_timeout,
                                                bool(self.loop.nonfinite[k]))
            values = health.agent_values(
                rate, late, self.ticks.late_total, odom, sensed, int(self.heard[k]),
                _mode_name(mode, k, self.loop.has_goal[k]), self.loop.safety_cuts(k))
            agent.publish_health(level, message, values, now.to_msg())


def _mode_name(mode, k, has_goal):
    """Return robot ``k``'s mode for its health report: the law's, 'no goal' or 'n/a'."""
    if not has_goal:
        return 'no goal'
    return 'n/a' if mode is None else MODES[mode[k]]
