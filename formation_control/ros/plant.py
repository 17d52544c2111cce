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
What a team's agents drive: their own bicycles, or robots outside the process (math S1.1).

Both backends offer one contract to local_team: ``sample(now)`` brings the control loop's
state to the present and returns which robots' poses are current; ``command(u)`` takes the
inputs (K, 2) chosen at that sample; ``close()`` says what went wrong over the run.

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

from .wire import CMD_VEL, drive_qos, ODOM, odometry_pose, odometry_speed
from ..core import twist
from ..core.peer_table import NEVER


class InternalPlant:
    """The robots' own bicycles in ``loop``, stepped on ``node``'s clock."""

    def __init__(self, node, agents, loop):
        self.node, self.loop, self.cfg = node, loop, loop.cfg
        self.last_u = np.zeros((len(agents), 2))
        self.last_tick = None
        self.late_ticks, self.longest_late = 0, 0.0
        self.ever = np.ones(len(agents), dtype=bool)    # every pose known from the start

    def sample(self, now):
        held = self.held_interval(now)
        if held > 0.0:
            self.loop.advance(self.last_u, held)
        return np.ones(len(self.last_u), dtype=bool)

    def command(self, u, now=None):
        self.last_u = u

    def held_interval(self, now):
        """
        Seconds since the last tick; the loop holds the input for H of them at most.

        A tick later than H (the input ran out, the cars stood still) is late: the first is
        logged, later ones are counted, and close() logs the count.
        """
        last, self.last_tick = self.last_tick, now
        if last is None:
            return 0.0
        dt = (now - last).nanoseconds * 1e-9
        limit = self.cfg.hold_horizon
        if dt > limit:
            self.late_ticks += 1
            self.longest_late = max(self.longest_late, dt)
            if self.late_ticks == 1:
                self.node.get_logger().warn(
                    f'control tick {dt * 1e3:.0f} ms after the last: the input ran out after '
                    f'{limit * 1e3:.0f} ms (hold_limit, hold_min_time) and the car stood '
                    'still for the rest (later late ticks are counted, the count is logged at '
                    'the end)')
        return max(dt, 0.0)

    def odometry_age(self, now):
        """None: the agent integrates its own car; there is no odometry to wait for."""
        return None

    def close(self):
        """Say how many ticks came late, if any did: the process stops."""
        if self.late_ticks:
            self.node.get_logger().warn(
                f'{self.late_ticks} control tick(s) came more than the hold horizon '
                f'{self.cfg.hold_horizon * 1e3:.0f} ms after the last (longest '
                f'{self.longest_late * 1e3:.0f} ms)')


class ExternalPlant:
    """Robots that report odometry and take velocity commands, one per agent of the team."""

    def __init__(self, node, agents, loop):
        self.node, self.agents, self.loop, self.cfg = node, agents, loop, loop.cfg
        k = len(agents)
        self.odom = np.zeros((k, 3))
        self.odom_speed = np.zeros(k)     # twist.linear.x: the robot's speed (M1c)
        self.heard_at = np.full(k, NEVER, dtype=np.int64)   # lockstep: the stamp [ns]
        self.heard_wall = np.full(k, -np.inf)                # time.monotonic() [s]
        self.was_current = np.zeros(k, dtype=bool)
        self.ever = np.zeros(k, dtype=bool)
        self.ignored = 0
        self.listeners = []        # f(), called after each odometry message (lockstep)
        self.received = np.zeros(k, dtype=np.int64)           # odometry messages so far
        self.used = np.zeros(k, dtype=np.int64)               # ... of them blended in
        self.last_sample, self.last_u = None, np.zeros((k, 2))
        qos = drive_qos(self.cfg)
        self.cmd_pubs = [a.create_publisher(TwistStamped, a.topic(CMD_VEL), qos) for a in agents]
        for row, agent in enumerate(agents):
            agent.create_subscription(Odometry, agent.topic(ODOM),
                                      lambda m, row=row: self.on_odometry(row, m), qos)
        if not self.cfg.lockstep:    # a watchdog on wall time: it runs when /clock stops too
            node.create_timer(self.cfg.odom_timeout / 5, self.watchdog,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))

    def on_odometry(self, row, msg):
        pose = odometry_pose(msg)
        if pose is None:
            self.ignored += 1
            self.agents[row].get_logger().warn(
                f'odometry ignored: position or orientation not finite, out of range or not a '
                f'rotation; the last good one is kept ({self.ignored} ignored so far)',
                throttle_duration_sec=1.0)
            return
        self.odom[row] = pose
        speed = odometry_speed(msg)
        self.odom_speed[row] = self.odom_speed[row] if speed is None else speed
        self.heard_at[row] = Time.from_msg(msg.header.stamp).nanoseconds
        self.heard_wall[row] = time.monotonic()
        self.received[row] += 1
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
        Estimate each robot's state from its newest odometry (M1b).

        The estimate moves with the last command since the last sample and is pulled towards
        each new odometry by odom_blend (1: the odometry as it is; the first one is taken
        whole). A robot silent for odom_timeout is not current.
        """
        current = self.current(now)
        if self.last_sample is not None and self.cfg.odom_blend < 1.0:
            held = (now.nanoseconds - self.last_sample) * 1e-9
            if held > 0.0:
                # the steering is already the commanded one (command()): hold it
                speed = np.where(self.was_current, self.last_u[:, 0], 0.0)
                self.loop.advance(np.column_stack([speed, np.zeros_like(speed)]), held)
        self.last_sample = now.nanoseconds
        q = self.loop.state
        new = current & (self.received != self.used)
        self.used = np.where(new, self.received, self.used)
        gain = np.where(self.ever, self.cfg.odom_blend, 1.0)
        self.loop.state = np.where(new[:, None], np.column_stack(
            [twist.blend(q, self.odom, gain), q[:, 3], self.odom_speed]), q)
        self.ever |= current
        self._log_changes(current)
        self.was_current = current
        return current

    def _log_changes(self, current):
        for row in np.flatnonzero(current != self.was_current):
            log = self.agents[row].get_logger()
            if current[row]:
                log.info('odometry received: driving')
            elif self.ever[row]:
                log.warn(f'no odometry for {self.cfg.odom_timeout:g} s (odom_timeout): '
                         'commanding zero velocity until it returns')

    def command(self, u, now=None):
        """
        Send (V, w_z) with the steering reached by the end of the period (M1a).

        Stamped ``now`` (the sample's time; default the node's clock).
        """
        cfg, q = self.cfg, self.loop.state
        u = np.where(self.was_current[:, None], u, 0.0)
        self.last_u = u
        w_z, q[:, 3] = twist.command(u, q[:, 3], cfg.period, cfg.wheelbase, cfg.max_steering)
        stamp = (self.node.get_clock().now() if now is None else now).to_msg()
        for row, (v, w) in enumerate(zip(u[:, 0], w_z)):
            self._publish(row, v, w, stamp)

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
