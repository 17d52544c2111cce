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
The ROS side of what a team's agents drive (math S1.1; the contract: control/plant.py).

- InternalPlant (plant: internal): each robot's bicycle, integrated in the process under
  the held input, for at most H (math S4.4).
- ExternalPlant (plant: external): the pose from nav_msgs/Odometry on ``odom``, the input
  sent as a TwistStamped on ``cmd_vel`` (M1a); the steering is the one last commanded while
  moving, since a twist cannot say it at standstill.
"""
import time

from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.time import Time

from ..wire import CMD_VEL, drive_qos, ODOM, odometry_pose, odometry_speed
from ...control.plant import HeldInput, OdometryEstimate, Plant
from ...core.peer_table import NEVER


class InternalPlant(Plant):
    """The robots' own bicycles in ``loop``, stepped on ``node``'s clock."""

    def __init__(self, node, agents, loop):
        self.node, self.loop = node, loop
        self.last_u = np.zeros((len(agents), 2))
        self.held = HeldInput(loop.cfg.hold_horizon)
        self.known = np.ones(len(agents), dtype=bool)    # every pose known from the start

    def sample(self, now):
        held = self.held.interval(now.nanoseconds)
        if self.held.late == 1 and held > self.held.horizon:
            self.node.get_logger().warn(
                f'control tick {held * 1e3:.0f} ms after the last: the input ran out after '
                f'{self.held.horizon * 1e3:.0f} ms (hold_limit, hold_min_time) and the car '
                'stood still for the rest (later late ticks are counted, the count is logged '
                'at the end)')
        if held > 0.0:
            self.loop.advance(self.last_u, held)
        return np.ones(len(self.last_u), dtype=bool)

    def command(self, u, now=None):
        self.last_u = u

    def close(self):
        """Say how many ticks came late, if any did: the process stops."""
        if self.held.late:
            self.node.get_logger().warn(
                f'{self.held.late} control tick(s) came more than the hold horizon '
                f'{self.held.horizon * 1e3:.0f} ms after the last (longest '
                f'{self.held.longest * 1e3:.0f} ms)')


class ExternalPlant(Plant):
    """Robots that report odometry and take velocity commands, one per agent of the team."""

    def __init__(self, node, agents, loop):
        self.node, self.agents, self.loop, self.cfg = node, agents, loop, loop.cfg
        k = len(agents)
        self.estimate = OdometryEstimate(k, self.cfg.odom_blend)
        self.heard_at = np.full(k, NEVER, dtype=np.int64)   # lockstep: the stamp [ns]
        self.heard_wall = np.full(k, -np.inf)                # time.monotonic() [s]
        self.was_current = np.zeros(k, dtype=bool)
        self.ignored = 0
        self.listeners = []        # f(), called after each odometry message (lockstep)
        qos = drive_qos(self.cfg)
        self.cmd_pubs = [a.create_publisher(TwistStamped, a.topic(CMD_VEL), qos) for a in agents]
        for row, agent in enumerate(agents):
            agent.create_subscription(Odometry, agent.topic(ODOM),
                                      lambda m, row=row: self.on_odometry(row, m), qos)
        if not self.cfg.lockstep:    # a watchdog on wall time: it runs when /clock stops too
            node.create_timer(self.cfg.odom_timeout / 5, self.watchdog,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def known(self):
        return self.estimate.known

    def on_odometry(self, row, msg):
        pose = odometry_pose(msg)
        if pose is None:
            self.ignored += 1
            self.agents[row].get_logger().warn(
                f'odometry ignored: position or orientation not finite, out of range or not a '
                f'rotation; the last good one is kept ({self.ignored} ignored so far)',
                throttle_duration_sec=1.0)
            return
        self.estimate.heard(row, pose, odometry_speed(msg))
        self.heard_at[row] = Time.from_msg(msg.header.stamp).nanoseconds
        self.heard_wall[row] = time.monotonic()
        for listener in self.listeners:
            listener()

    def current(self, now):
        """
        Return which robots' odometry is current, (K,) bool.

        Heard within odom_timeout of wall time (whatever the ROS clock does); in lockstep,
        stamped with this step, ``now``.
        """
        if self.cfg.lockstep:
            return self.heard_at == now.nanoseconds
        return self.odometry_age(now) <= self.cfg.odom_timeout

    def odometry_age(self, now):
        """
        Return each robot's odometry age [s], (K,), inf before the first.

        On wall time (as ``current``); in lockstep, from its stamp to ``now`` (a Time).
        """
        if self.cfg.lockstep:
            return np.where(self.heard_at == NEVER, np.inf,
                            (now.nanoseconds - self.heard_at) * 1e-9)
        return time.monotonic() - self.heard_wall

    def watchdog(self):
        """Command zero to a robot whose odometry went silent, between ticks too."""
        silent = self.was_current & ~self.current(None)
        if not np.any(silent):
            return
        self._log_changes(self.was_current & ~silent)
        self.was_current = self.was_current & ~silent
        stamp = self.node.get_clock().now().to_msg()
        for row in np.flatnonzero(silent):
            self._publish(row, 0.0, 0.0, stamp)

    def sample(self, now):
        """
        Estimate each robot's state from its newest odometry (M1b, OdometryEstimate).

        A robot silent for odom_timeout is not current.
        """
        current = self.current(now)
        self.estimate.sample(self.loop, now.nanoseconds, current, self.was_current)
        self._log_changes(current)
        self.was_current = current
        return current

    def _log_changes(self, current):
        for row in np.flatnonzero(current != self.was_current):
            log = self.agents[row].get_logger()
            if current[row]:
                log.info('odometry received: driving')
            elif self.estimate.known[row]:
                log.warn(f'no odometry for {self.cfg.odom_timeout:g} s (odom_timeout): '
                         'commanding zero velocity until it returns')

    def command(self, u, now=None):
        """
        Send (V, w_z) with the steering reached by the end of the period (M1a).

        Stamped ``now`` (the sample's time; default the node's clock).
        """
        v, w_z = self.estimate.command(self.loop, u, self.was_current)
        stamp = (self.node.get_clock().now() if now is None else now).to_msg()
        for row, (v_row, w_row) in enumerate(zip(v, w_z)):
            self._publish(row, v_row, w_row, stamp)

    def _publish(self, row, v, w_z, stamp):
        msg = TwistStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = 'base_link'
        msg.twist.linear.x, msg.twist.angular.z = float(v), float(w_z)
        self.cmd_pubs[row].publish(msg)

    def close(self):
        """Stop the robots: a last zero command each."""
        self.was_current[:] = False
        self.command(np.zeros((len(self.agents), 2)))


def make(node, agents, loop):
    """Return the backend the parameter ``plant`` names."""
    return (ExternalPlant if loop.cfg.plant == 'external' else InternalPlant)(node, agents, loop)
