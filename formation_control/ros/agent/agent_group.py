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
Several agent nodes in one process, on one executor.

Each is still its own node, namespace and topics (/robot_<i>/...). One process is one DDS
participant, so a team larger than LOCALHOST discovery's ~30 processes fits (math S7).
The agents are stepped together (local_team: one law call per tick for all of them) and
share one peer table, fed by one subscription per topic of the robots in other processes
(node /agent_group_<A>/peers); the group's own robots hand their poses to it directly, as
an intra-process channel would.

    ros2 run formation_control agent_group --robots 0:16 --ros-args \
        --params-file config/formation.yaml     # or: formation-agent-group --robots 0:16 ...

Without --poses, each robot starts at its pose in the seeded scenario (math S5), as an
agent node without initial_pose does.
"""
from rclpy.node import Node
from rclpy.parameter import Parameter

from . import local_team
from .agent_node import AgentNode
from ..spinning import run
from ..wire import robot_namespace

PROGRAM = 'formation-agent-group'


def main(robots, poses, args):
    """
    Run the agents of ``robots`` (a range of ids) with the ROS arguments ``args``.

    They start at ``poses`` ({id: [x, y, theta]}); a robot not in it starts at its seeded
    pose.
    """
    def make():
        agents = [AgentNode(namespace=robot_namespace(i), parameter_overrides=[
            Parameter('robot_id', value=i),
            *([Parameter('initial_pose', value=poses[i])] if i in poses else [])])
            for i in robots]
        feed = Node('peers', namespace=f'/agent_group_{robots[0]}')
        feed.team = local_team.start(feed, agents)
        nodes.extend([feed] + agents)
        return nodes

    nodes = []
    run(PROGRAM, make, args, at_exit=lambda reason: nodes[0].team.close())


if __name__ == '__main__':
    from ..entry_points import agent_group
    agent_group()
