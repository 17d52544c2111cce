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
The agent node: one robot.

It integrates its own bicycle dynamics, runs its local law on the neighbours it senses within R,
and publishes its pose on /robot_<i>/pose.

    ros2 run formation_control agent --ros-args -r __ns:=/robot_3 -p robot_id:=3 \
        --params-file config/formation.yaml          # or: formation-agent --ros-args ...

The node holds the robot's parameters, publishers and logger; the stepping (dynamics, law,
sensing) is local_team's, shared with the agent group.
"""
import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose2D
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from . import local_team
from .. import ros_params
from ..spinning import run
from ..wire import (diagnostic_array, DIAGNOSTICS, DIAGNOSTICS_QOS, POSE, POSE_QOS,
                    robot_namespace, telemetry_qos, TELEMETRY_TOPIC)
from ...core import params, scenario
from ...core.param_tables import AGENT_TABLE, NODE_LAYERS


class AgentNode(Node):
    def __init__(self, **node_options):
        """
        Build the agent; ``node_options`` go to rclpy's Node.

        (namespace, parameter_overrides, cli_args): an agent group runs several agents in one
        process this way.
        """
        super().__init__('agent', **node_options)
        values = ros_params.declare(self, NODE_LAYERS['agent'])
        settings = ros_params.declare(self, AGENT_TABLE)
        self.cfg = params.validate(values)
        self.robot_id = settings['robot_id']
        if self.robot_id >= self.cfg.num_robots:
            raise params.ConfigError(f"parameter 'robot_id' = {self.robot_id} is invalid: allowed "
                                     f'0 .. num_robots - 1 = {self.cfg.num_robots - 1}')
        if self.cfg.model != 'car':
            raise params.ConfigError(f"parameter 'model' = {self.cfg.model!r} is invalid for an "
                                     'agent node: allowed car')
        self.initial_pose = self._initial_pose(settings.get('initial_pose', []))
        self.prefix = ('' if self.get_namespace() != '/'
                       else robot_namespace(self.robot_id).lstrip('/') + '/')
        self.pose_pub = self.create_publisher(Pose2D, self.topic(POSE), POSE_QOS)
        self.telemetry_pub = self.create_publisher(Float64MultiArray, self.topic(TELEMETRY_TOPIC),
                                                   telemetry_qos(self.cfg))
        self.health_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)

    def topic(self, name):
        """Return the robot's own topic ``name``, under its namespace (/robot_<i>/ if none)."""
        return self.prefix + name

    def _initial_pose(self, given):
        if not given:
            return [float(v) for v in scenario.from_config(self.cfg)[self.robot_id]]
        if len(given) != 3 or not all(math.isfinite(v) for v in given):
            raise params.ConfigError(f"parameter 'initial_pose' = {given} is invalid: allowed "
                                     '[x, y, theta], three finite numbers')
        return given

    def publish_pose(self, pose):
        self.pose_pub.publish(Pose2D(x=float(pose[0]), y=float(pose[1]), theta=float(pose[2])))

    def publish_health(self, level, message, values, stamp):
        """Publish the robot's DiagnosticStatus (health.py) on /diagnostics."""
        self.health_pub.publish(diagnostic_array(stamp, [
            (level, f'formation_control: robot_{self.robot_id}', message,
             robot_namespace(self.robot_id), values)]))

    def publish_telemetry(self, values):
        """``values`` in the order of wire.TELEMETRY."""
        self.telemetry_pub.publish(Float64MultiArray(data=values))


def main(args=None):
    agents = []

    def make():
        agent = AgentNode()
        agent.team = local_team.start(agent, [agent])
        agents.append(agent)
        return agents
    run('formation-agent', make, args, at_exit=lambda reason: agents[0].team.close())


if __name__ == '__main__':
    from ..entry_points import agent
    agent()
