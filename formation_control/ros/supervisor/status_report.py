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
What the supervisor says of the run while it goes: /formation_status, /diagnostics, the log.

Once per DIAGNOSTICS_PERIOD: the status (JSON on STATUS and status.json), its health on
/diagnostics (levels: health.supervisor_level), a progress line in the log; and a robot id
published twice (two agents started with one robot_id) is reported once.
"""
import json

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from std_msgs.msg import String

from .. import health
from ..wire import (diagnostic_array, DIAGNOSTICS, DIAGNOSTICS_QOS, POSE, robot_topic, STATUS,
                    VIEW_QOS)
from ...core.metrics import within_tolerance


# s: how long a killed process's endpoints stay in the ROS graph (Fast DDS's participant
# lease, 20 s by default, measured 19.7 s), with a margin
ENDPOINT_LINGER = 25.0


class StatusReport:
    """``node``'s status and health publishers; ``record(topic, msg)`` keeps each message."""

    def __init__(self, node, record, start_timeout):
        self.node, self.record, self.start_timeout = node, record, start_timeout
        self.status_pub = node.create_publisher(String, STATUS, VIEW_QOS)
        self.health_pub = node.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        self.duplicates = set()          # robot ids with two publishers

    def find_duplicates(self, n, returned=()):
        """
        Log each robot id of n whose pose topic has two publishers, once.

        Not the robots ``returned`` (lost, or heard again within ENDPOINT_LINGER after going
        silent): a killed agent's publisher stays in the graph until its DDS lease runs out,
        and beside its restarted self it would count twice.
        """
        for i in set(range(n)) - set(returned) - self.duplicates:
            topic = robot_topic(i, POSE)
            if self.node.count_publishers(topic) > 1:
                self.node.get_logger().error(f'two publishers on {topic}: duplicate robot_id '
                                             f'{i}')
                self.duplicates.add(i)

    def status(self, t, started, finished, metrics, liveness, poses):
        """
        Return the run's status: at run time ``t`` [s], ``started`` and ``finished`` or not.

        ``metrics`` the run's Metrics, ``liveness`` its Liveness, ``poses`` the robots' last.
        """
        pos, head = metrics.final if metrics.final else (np.array([]), np.array([]))
        return {'t': t, 'started': started,
                'converged_robots': int(within_tolerance(pos, head).sum()),
                'num_robots': len(poses),
                'min_separation': float(metrics.min_separation[0]),
                'collisions': len(metrics.collision_pairs[0]),
                'lost': sorted(liveness.lost), 'lost_events': liveness.events,
                'duplicate_ids': sorted(self.duplicates), 'finished': finished,
                'poses': poses}

    def publish(self, status, waited):
        """Publish ``status`` (a dict) on STATUS and its health, ``waited`` [s] since start."""
        msg = String(data=json.dumps(status))
        self.status_pub.publish(msg)
        self.record(STATUS, msg)
        level, message = health.supervisor_level(status, waited, self.start_timeout)
        values = [('started', str(status['started'])), ('t [s]', f"{status['t']:.2f}"),
                  ('at goal', f"{status['converged_robots']}/{status['num_robots']}"),
                  ('min separation [m]', f"{status['min_separation']:.3f}"),
                  ('collisions', str(status['collisions'])), ('lost', str(status['lost'])),
                  ('finished', str(status['finished']))]
        self.health_pub.publish(diagnostic_array(self.node.get_clock().now().to_msg(), [
            (level, 'formation_control: supervisor', message,
             self.node.get_fully_qualified_name(), values)]))
        if status['started']:
            self.node.get_logger().info(
                f"progress t = {status['t']:.1f} s, at goal {status['converged_robots']}/"
                f"{status['num_robots']}, min separation {status['min_separation']:.3f} m, "
                f"collisions {status['collisions']}, lost {status['lost']}")
