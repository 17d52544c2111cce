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
The subscriptions that feed an agent process's PeerTable: poses, lockstep odometry, goals.

PeerTable (core/peer_table.py) is the pure part; here are the messages' checks and logs.
"""
from geometry_msgs.msg import Pose2D
from nav_msgs.msg import Odometry
from rclpy.time import Time

from ..wire import BAD_POSE, GOAL_QOS, odometry_pose, pose_is_finite, POSE_QOS


class TableFeed:
    """
    Subscriptions of ``node`` that feed ``table``.

    A bad message is counted and logged (a bad pose at most once a second) and leaves the last
    good view in place.
    """

    def __init__(self, node, table):
        self.node, self.table = node, table
        self.ignored = 0
        self.listeners = []        # f(), called after each odometry message (lockstep)

    def pose(self, j, topic):
        def heard(msg):
            if pose_is_finite(msg):
                self.table.hear_pose(j, (msg.x, msg.y, msg.theta),
                                     self.node.get_clock().now().nanoseconds)
                return
            self.ignored += 1
            self.node.get_logger().warn(
                f'pose of robot {j} {_values(msg)} ignored: {BAD_POSE}; the last good one is kept '
                f'({self.ignored} ignored so far)', throttle_duration_sec=1.0)
        self.node.create_subscription(Pose2D, topic, heard, POSE_QOS)

    def odometry(self, j, topic, qos):
        """Lockstep: robot j's pose from its stamped odometry, heard as of its stamp."""
        def heard(msg):
            pose = odometry_pose(msg)
            if pose is not None:
                self.table.hear_pose(j, pose, Time.from_msg(msg.header.stamp).nanoseconds)
                for listener in self.listeners:
                    listener()
        self.node.create_subscription(Odometry, topic, heard, qos)

    def goal(self, j, topic):
        def heard(msg):
            if pose_is_finite(msg):
                self.table.hear_goal(j, (msg.x, msg.y, msg.theta))
                return
            self.node.get_logger().error(
                f'goal of robot {j} {_values(msg)} rejected: {BAD_POSE}; keeping the previous '
                'goal')
        self.node.create_subscription(Pose2D, topic, heard, GOAL_QOS)


def _values(msg):
    return f'({msg.x}, {msg.y}, {msg.theta})'
