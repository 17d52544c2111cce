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
The world node: every car of the team, for agents with ``plant: external`` (math S1.1).

It stands in for a robot simulator such as Gazebo: each car is the project's bicycle
(control/world.py), driven by the TwistStamped on /robot_<i>/cmd_vel, reporting
nav_msgs/Odometry on /robot_<i>/odom (frame ``odom``, child ``robot_<i>/base_link``).

    ros2 run formation_control world --ros-args -p publish_clock:=true \
        --params-file config/formation.yaml            # or: formation-world --ros-args ...

With ``publish_clock`` it owns the time: it steps one control period per
1 / (rate_hz realtime_factor) s of wall time and publishes /clock (rosgraph_msgs/Clock);
agents and supervisor then run with use_sim_time:=true. Without it, it steps on its own
clock at rate_hz. With ``lockstep`` (a team parameter) it owns the time too, and steps only
when it holds every car's command stamped with the current step: agents on use_sim_time
then make a deterministic run.
"""
import json
import time

from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg

from . import ros_params
from .spinning import run
from .wire import CLOCK, CMD_VEL, drive_qos, ODOM, robot_topic, twist_is_finite
from ..control.world import World
from ..core import params, scenario
from ..core.param_tables import NODE_LAYERS, WORLD_TABLE
from ..core.twist import quaternion_from_yaw

RESEND = 0.5      # s of wall time: a stalled lockstep step's odometry is sent again


class WorldNode(Node):
    def __init__(self, **node_options):
        """Build the world; ``node_options`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('world', **node_options)
        self.cfg = params.validate(ros_params.declare(self, NODE_LAYERS['world']))
        settings = ros_params.declare(self, WORLD_TABLE)
        n = self.cfg.num_robots
        engine = World
        if settings['engine'] == 'bullet':
            from ..control.bullet_world import BulletWorld as engine     # pybullet: only here
        self.world = engine(self.cfg, self._initial_poses(settings['initial_poses_file']),
                            settings['command_latency'], settings['command_timeout'],
                            (settings['odom_noise_position'], settings['odom_noise_yaw']),
                            settings['noise_seed'])
        self.touching, self.contacts = set(), 0      # ground truth of the bullet engine
        self.ignored = 0
        qos = drive_qos(self.cfg)
        self.odom_pubs = [self.create_publisher(Odometry, robot_topic(i, ODOM), qos)
                          for i in range(n)]
        for i in range(n):
            self.create_subscription(TwistStamped, robot_topic(i, CMD_VEL),
                                     lambda m, i=i: self.on_command(i, m), qos)
        self.answered = np.zeros(n, dtype=bool)      # lockstep: a command for this step
        self.stalled_since = time.monotonic()
        self.owns_time = settings['publish_clock'] or self.cfg.lockstep
        if self.owns_time:
            self.clock_pub = self.create_publisher(ClockMsg, CLOCK, 10)
            self.sim_time = Time()
            wall = Clock(clock_type=ClockType.STEADY_TIME)
            self.create_timer(self.cfg.period / settings['realtime_factor'], self.step, clock=wall)
        else:
            self.create_timer(self.cfg.period, self.step)
        self.get_logger().info(
            f"{n} cars ({settings['engine']} engine), {self.cfg.rate_hz:g} Hz"
            + (f", publishing /clock at {settings['realtime_factor']:g}x real time"
               if self.owns_time else '')
            + (', in lockstep (a step once every car has its command)' if self.cfg.lockstep
               else '') + '; waiting for commands on /robot_<i>/cmd_vel')
        self.publish_odometry(self.now())

    def _initial_poses(self, path):
        if not path:
            return scenario.from_config(self.cfg)
        given = params.read_pose_file(path)
        missing = sorted(set(range(self.cfg.num_robots)) - set(given))
        if missing:
            raise params.ConfigError(f"parameter 'initial_poses_file' = {path!r} is invalid: "
                                     f'no pose for robot(s) {missing}')
        return np.array([given[i] for i in range(self.cfg.num_robots)])

    def now(self):
        return self.sim_time if self.owns_time else self.get_clock().now()

    def on_command(self, i, msg):
        if not twist_is_finite(msg):
            self.ignored += 1
            self.get_logger().warn(f'command of robot {i} ignored: not finite or out of range '
                                   f'({self.ignored} ignored so far)', throttle_duration_sec=1.0)
            return
        if self.cfg.lockstep:
            if Time.from_msg(msg.header.stamp).nanoseconds != self.sim_time.nanoseconds \
                    or self.answered[i]:
                return                 # not this step's command (late, or a repeat)
            self.answered[i] = True
        # on its own clock the world's time is the stamps' (the agents are on /clock)
        stamp = Time.from_msg(msg.header.stamp).nanoseconds * 1e-9 if self.owns_time else None
        self.world.command(i, msg.twist.linear.x, msg.twist.angular.z, stamp)

    def step(self):
        """
        Advance every car one period, then report: odometry, and /clock if owned.

        In lockstep only once every car has its command for this step; while it waits, the
        step's odometry and clock go out again every RESEND s, for a node that starts late.
        """
        if self.cfg.lockstep and not self.answered.all():
            if time.monotonic() - self.stalled_since > RESEND:
                self.stalled_since = time.monotonic()
                self.publish_odometry(self.sim_time)
                self.clock_pub.publish(ClockMsg(clock=self.sim_time.to_msg()))
            return
        self.answered[:] = False
        self.stalled_since = time.monotonic()
        self.world.step(self.cfg.period)
        self._watch_contacts()
        if self.owns_time:
            self.sim_time = self.sim_time + Duration(nanoseconds=round(self.cfg.period * 1e9))
        now = self.now()
        self.publish_odometry(now)
        if self.owns_time:
            self.clock_pub.publish(ClockMsg(clock=now.to_msg()))

    def _watch_contacts(self):
        """Log each contact between two cars' bodies as it begins (the bullet engine's)."""
        if not hasattr(self.world, 'contacts'):
            return
        now = set(self.world.contacts())
        for i, j in sorted(now - self.touching):
            self.contacts += 1
            self.get_logger().warn(f'cars {i} and {j} touch (pybullet contact points, '
                                   f't = {self.world.time:.2f} s)')
        self.touching = now

    def publish_odometry(self, now):
        pose, speed = self.world.odometry()
        qx, qy, qz, qw = quaternion_from_yaw(pose[:, 2])
        stamp = now.to_msg()
        for i, pub in enumerate(self.odom_pubs):
            msg = Odometry()
            msg.header.stamp = stamp
            msg.header.frame_id = 'odom'
            msg.child_frame_id = f'robot_{i}/base_link'
            p = msg.pose.pose
            p.position.x, p.position.y = float(pose[i, 0]), float(pose[i, 1])
            p.orientation.x, p.orientation.y = float(qx[i]), float(qy[i])
            p.orientation.z, p.orientation.w = float(qz[i]), float(qw[i])
            msg.twist.twist.linear.x = float(speed[i, 0])
            msg.twist.twist.angular.z = float(speed[i, 1])
            pub.publish(msg)

    def close(self):
        """Log every car's true pose (x, y, theta wrapped), unaffected by odometry noise."""
        poses = self.world.true_poses()
        self.get_logger().info('final true poses: ' + json.dumps(
            {str(i): [round(float(v), 6) for v in p] for i, p in enumerate(poses)}))
        if hasattr(self.world, 'contacts'):
            self.get_logger().info(f'body contacts (pybullet): {self.contacts}')


def main(args=None):
    nodes = []

    def make():
        nodes.append(WorldNode())
        return nodes
    run('formation-world', make, args, at_exit=lambda reason: nodes[0].close())


if __name__ == '__main__':
    from .entry_points import world
    world()
