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
The intruder node: a robot that ignores the team, driving a line or a circle (math S4.5).

It publishes its Pose2D on <ns>/pose (e.g. /intruder_0/pose), a robot topic outside the
team: agents with ``intruders`` >= 1 sense it within R like a neighbour that never yields.

    ros2 run formation_control intruder --ros-args -r __ns:=/intruder_0 \
        -p "intruder:=[-10.0, 0.0, 0.0, 1.0]"           # or: formation-intruder --ros-args ...

Its time starts when robot 0's goal is first heard (``start_on_goal``, the run's start), or
at once; it stops after ``duration`` seconds of its run, standing where it is.
"""
from geometry_msgs.msg import Pose2D
from rclpy.node import Node

from . import ros_params
from .spinning import run
from .wire import GOAL, GOAL_QOS, POSE, POSE_QOS, robot_topic
from ..core import params
from ..core.intruder import Path
from ..core.param_tables import INTRUDER_TABLE


class IntruderNode(Node):
    def __init__(self):
        super().__init__('intruder')
        settings = ros_params.declare(self, INTRUDER_TABLE)
        params.validate({'intruder': settings['intruder']})      # a bad path: refused, naming it
        if not settings['intruder']:
            raise params.ConfigError("parameter 'intruder' = [] is invalid: allowed "
                                     '[x0, y0, heading, speed(, turn_radius)]')
        self.path, self.duration = Path.of(settings['intruder']), settings['duration']
        self.pub = self.create_publisher(Pose2D, POSE, POSE_QOS)
        self.t0 = None
        if settings['start_on_goal']:
            self.create_subscription(Pose2D, robot_topic(0, GOAL), self.on_goal, GOAL_QOS)
        else:
            self.on_goal(None)
        self.create_timer(1.0 / settings['rate_hz'], self.tick)
        x, y, th = self.path.pose(0.0)
        self.get_logger().info(f'intruder at ({x:.2f}, {y:.2f}, {th:.2f}), '
                               f'{self.path.speed:g} m/s; '
                               f"{'waiting for the goals' if self.t0 is None else 'driving'}")

    def on_goal(self, _msg):
        if self.t0 is None:
            self.t0 = self.get_clock().now()

    def tick(self):
        t = 0.0 if self.t0 is None else (self.get_clock().now() - self.t0).nanoseconds * 1e-9
        x, y, th = self.path.pose(min(t, self.duration))
        self.pub.publish(Pose2D(x=x, y=y, theta=th))


def main(args=None):
    run('formation-intruder', lambda: [IntruderNode()], args)


if __name__ == '__main__':
    from .entry_points import intruder
    intruder()
