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

The formation parameters (formation, formation_radius, formation_spacing, formation_poses,
formation_path, formation_speed) are dynamic on the supervisor: a change is checked (a
formation that cannot be built, or a path some slot cannot follow, is refused, naming the
parameter) and then the goals are re-published. With a formation_path the centre's path
goes out on /formation/path (latched) and each robot's goal is its slot where the path
ends: the agents take the shape from the goals, the speed and start from the path.
"""
from geometry_msgs.msg import Pose2D
from nav_msgs.msg import Path
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration

from ..wire import GOAL, GOAL_QOS, PATH, path_message, PATH_QOS, robot_topic
from ...core import formation_path, formations, params

FORMATION_PARAMS = ('formation', 'formation_radius', 'formation_spacing', 'formation_poses',
                    'formation_path', 'formation_speed')
LISTS = ('formation_poses', 'formation_path')


def formation_overrides(changed):
    """{name: value} of the formation parameters among ``changed`` ROS parameters."""
    return {p.name: (list(p.value) if p.name in LISTS else p.value)
            for p in changed if p.name in FORMATION_PARAMS}


class FormationGoals:
    """
    ``node``'s goal publishers, one per robot of ``cfg``, and the path's publisher.

    ``record(topic, msg)`` keeps each message sent. ``goals`` (N, 3): the formation's (with
    a path, its slots at the end); ``path`` the moving formation (formation_path.FormationPath,
    offsets (N, 2)) or None, its start on the run's clock; ``cfg`` the configuration they
    were made from.
    """

    def __init__(self, node, cfg, record):
        self.record = record
        self._take(cfg, cfg.formation_start)
        self.pubs = [node.create_publisher(Pose2D, robot_topic(i, GOAL), GOAL_QOS)
                     for i in range(cfg.num_robots)]
        self.path_pub = node.create_publisher(Path, PATH, PATH_QOS)

    def _take(self, cfg, start):
        """Build the goals (and the path, starting at ``start`` [s] of the run) of ``cfg``."""
        self.cfg, shape = cfg, formations.make(cfg)
        self.path = formation_path.of_config(cfg, shape)
        if self.path is None:
            self.goals = shape
            return
        path, offsets = self.path
        path.start = start
        self.goals = path.end_slots(offsets)

    def publish(self, t0):
        """Send the path (empty without one), then every robot its goal; ``t0`` the run's start."""
        msg = Path()
        if self.path is not None:
            path = self.path[0]
            stamp = t0 + Duration(nanoseconds=round(path.start * 1e9))
            msg = path_message(path, formation_path.waypoints_of(self.cfg.formation_path),
                               stamp.to_msg())
        self.path_pub.publish(msg)
        self.record(PATH, msg)
        for i, pub in enumerate(self.pubs):
            msg = Pose2D(x=float(self.goals[i, 0]), y=float(self.goals[i, 1]),
                         theta=float(self.goals[i, 2]))
            pub.publish(msg)
            self.record(robot_topic(i, GOAL), msg)

    def check(self, changed):
        """Refuse a formation or path that cannot be built or followed, naming the parameter."""
        try:
            cfg = params.validate(formation_overrides(changed), self.cfg)
            formation_path.of_config(cfg, formations.make(cfg))
        except params.ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def apply(self, changed, now):
        """
        Take the ``changed`` formation parameters; return whether the goals changed.

        A new path starts at ``now`` [s] of the run: it is followed from where the team is.
        """
        overrides = formation_overrides(changed)
        if not overrides:
            return False
        self._take(params.validate(overrides, self.cfg), now)
        return True
