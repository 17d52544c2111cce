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
The supervisor's run folder.

distances.csv (the gap between every pair's bodies, M19: for point robots their
distance), goal_errors.csv, bag/ (rosbag2, MCAP), status.json and summary.json. CSV
rows are flushed as they are written; the bag is kept in short complete parts until it is
closed (bag_recorder).
"""
import csv
import json
import os
import time

import numpy as np
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                QosReliability, QosTime)

from .bag_recorder import BagRecorder, recover_bag
from ...core.footprint import Body


def default_run_folder():
    """
    Return $ROS_HOME/formation_control/run_<date>_<time>.

    ROS_HOME defaults to ~/.ros, as for ROS 2's own logs.
    """
    home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return os.path.join(home, 'formation_control', time.strftime('run_%Y%m%d_%H%M%S'))


def fresh_folder(path):
    """
    ``path`` itself if it holds no run yet, else the first free ``path.K`` (K = 2, 3, ...).

    A run found cut short by a crash gets its bag rebuilt from the complete parts.
    """
    candidate, k = path, 1
    while os.path.exists(os.path.join(candidate, 'distances.csv')):
        recover_bag(os.path.join(candidate, 'bag'))
        k += 1
        candidate = f'{path}.{k}'
    os.makedirs(candidate, exist_ok=True)
    return candidate


def write_json(path, data):
    """Write ``data`` as JSON at ``path``, replaced at once (a reader never sees half a file)."""
    tmp = path + '.tmp'
    with open(tmp, 'w', encoding='utf-8') as fh:
        json.dump(data, fh, indent=2)
    os.replace(tmp, path)


def _qos_time(duration):
    sec, nsec = divmod(duration.nanoseconds, 10 ** 9)
    return QosTime(sec, nsec)


def bag_qos(profile):
    """Convert rclpy's QoSProfile to rosbag2 metadata's offered QoS (rmw's enum values)."""
    return Qos(QosHistory(profile.history.value), profile.depth,
               QosReliability(profile.reliability.value),
               QosDurability(profile.durability.value), _qos_time(profile.deadline),
               _qos_time(profile.lifespan), QosLiveliness(profile.liveliness.value),
               _qos_time(profile.liveliness_lease_duration),
               profile.avoid_ros_namespace_conventions)


class RunRecords:
    def __init__(self, out_dir, n, topics, body=None):
        """
        Open the run folder's records.

        ``topics``: [(topic, message type, rclpy QoSProfile)] to record in the bag; ``body``:
        the robots' footprint.Body (None: points).
        """
        self.folder = fresh_folder(out_dir)
        self.body = body if body is not None else Body()
        self.pairs = np.triu_indices(n, 1)
        self._distances = self._csv('distances.csv',
                                    ['t'] + [f'd_{i}_{j}' for i, j in zip(*self.pairs)])
        self._errors = self._csv('goal_errors.csv', ['t'] + [f'e_{i}' for i in range(n)]
                                 + [f'heading_deg_{i}' for i in range(n)])
        self.bag = BagRecorder(os.path.join(self.folder, 'bag'),
                               {topic: (kind, [bag_qos(qos)]) for topic, kind, qos in topics})

    def _csv(self, name, header):
        fh = open(os.path.join(self.folder, name), 'w', newline='', encoding='utf-8')
        writer = csv.writer(fh)
        writer.writerow(header)
        fh.flush()
        return fh, writer

    def sample(self, t, poses, pos_err, head_err):
        d = self.body.gaps(poses[self.pairs[0]], poses[self.pairs[1]])
        for (fh, writer), row in ((self._distances, d), (self._errors, np.r_[pos_err, head_err])):
            writer.writerow([f'{t:.4f}', *(f'{v:.6f}' for v in row)])
            fh.flush()

    def bag_write(self, topic, data, t_ns):
        if self.bag is not None:
            self.bag.write(topic, data, t_ns)

    def write_status(self, status):
        write_json(os.path.join(self.folder, 'status.json'), status)

    def write_summary(self, summary):
        write_json(os.path.join(self.folder, 'summary.json'), summary)

    def close(self):
        for fh, _ in (self._distances, self._errors):
            fh.close()
        if self.bag is not None:
            self.bag.close()
            self.bag = None
