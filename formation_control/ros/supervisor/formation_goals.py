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
The formation's goals, published to each robot, changeable at run time by parameter.

The formation parameters (formation, formation_radius, formation_spacing, formation_poses)
are dynamic on the supervisor: a change is checked (a formation that cannot be built is
refused, naming the parameter) and then the goals are re-published.
"""
from geometry_msgs.msg import Pose2D
from rcl_interfaces.msg import SetParametersResult

from ..wire import GOAL, GOAL_QOS, robot_topic
from ...core import formations, params

FORMATION_PARAMS = ('formation', 'formation_radius', 'formation_spacing', 'formation_poses')


def formation_overrides(changed):
    """{name: value} of the formation parameters among ``changed`` ROS parameters."""
    return {p.name: (list(p.value) if p.name == 'formation_poses' else p.value)
            for p in changed if p.name in FORMATION_PARAMS}


class FormationGoals:
    """
    ``node``'s goal publishers, one per robot of ``cfg``; ``record(topic, msg)`` keeps each.

    ``goals`` (N, 3): the formation's; ``cfg`` the configuration they were made from.
    """

    def __init__(self, node, cfg, record):
        self.cfg, self.record = cfg, record
        self.goals = formations.make(cfg)
        self.pubs = [node.create_publisher(Pose2D, robot_topic(i, GOAL), GOAL_QOS)
                     for i in range(cfg.num_robots)]

    def publish(self):
        """Send every robot its goal."""
        for i, pub in enumerate(self.pubs):
            msg = Pose2D(x=float(self.goals[i, 0]), y=float(self.goals[i, 1]),
                         theta=float(self.goals[i, 2]))
            pub.publish(msg)
            self.record(robot_topic(i, GOAL), msg)

    def check(self, changed):
        """Refuse a formation that cannot be built, naming the parameter (a parameter callback)."""
        try:
            formations.make(params.validate(formation_overrides(changed), self.cfg))
        except params.ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def apply(self, changed):
        """Take the ``changed`` formation parameters; return whether the goals changed."""
        overrides = formation_overrides(changed)
        if not overrides:
            return False
        self.cfg = params.validate(overrides, self.cfg)
        self.goals = formations.make(self.cfg)
        return True
