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
A rosbag2 (MCAP) recording that survives a crash.

Messages go to short complete bags, `parts/part_NNNN/`, closed every ``part_seconds``; a
kill loses at most the open part. ``close`` merges the parts, in order, into one bag
(readable by `ros2 bag info` / `ros2 bag play`, Foxglove, rosbags, mcap) and removes them.
After a crash, :func:`merge` joins whatever parts are complete. Each topic keeps the QoS
its publisher offered, so that `ros2 bag play` republishes latched topics as latched.
"""
import os
from pathlib import Path
import shutil
import time

from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores
import yaml

STORE = get_typestore(Stores.ROS2_JAZZY)
ROS_DISTRO = 'jazzy'


def _writer(path, topics):
    """Open a writer; return it and its connections (``topics``: {topic: (type, [Qos])})."""
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    return writer, {topic: writer.add_connection(topic, msgtype, typestore=STORE,
                                                 offered_qos_profiles=qos)
                    for topic, (msgtype, qos) in topics.items()}


class BagRecorder:
    def __init__(self, path, topics, part_seconds=2.0):
        """``topics``: {topic: (message type name, e.g. geometry_msgs/msg/Pose2D, [Qos])}."""
        self.path, self.topics, self.part_seconds = path, topics, part_seconds
        self.parts_dir = path + '.parts'
        os.makedirs(self.parts_dir, exist_ok=True)
        self.count = 0
        self.writer = None
        self._rotate()
        self._rotate()      # part 0 stays empty but complete: a bag even after an early kill

    def _rotate(self):
        if self.writer is not None:
            self.writer.close()
        part = os.path.join(self.parts_dir, f'part_{self.count:05d}')
        self.count += 1
        self.writer, self.connections = _writer(part, self.topics)
        self.opened = time.monotonic()

    def write(self, topic, data, t_ns):
        self.writer.write(self.connections[topic], t_ns, data)
        if time.monotonic() - self.opened > self.part_seconds:
            self._rotate()

    def close(self):
        """Close the open part and merge all parts into the bag."""
        if self.writer is None:
            return
        self.writer.close()
        self.writer = None
        merge(self.parts_dir, self.path)


def merge(parts_dir, path):
    """
    One bag at ``path`` from the complete parts in ``parts_dir``, which is then removed.

    No complete part (a recorder killed within its first part): an empty bag.
    """
    parts = [Path(parts_dir, p) for p in sorted(os.listdir(parts_dir))
             if Path(parts_dir, p, 'metadata.yaml').exists()]
    if not parts:
        _writer(path, {})[0].close()
    else:
        _copy(parts, path)
    _set_distro(path)
    shutil.rmtree(parts_dir)


def _copy(parts, path):
    """
    Write every message of the bags ``parts`` into one new bag at ``path``.

    Every part has the recorder's topics: their types and QoS come from the first part's
    metadata; the messages are copied as they are stored, part by part, from the parts'
    MCAP files (parsing each part's metadata cost ~0.1 s a part, 5 s for a 30 s run).
    """
    with AnyReader(parts[:1]) as reader:
        topics = {c.topic: (c.msgtype, c.ext.offered_qos_profiles) for c in reader.connections}
    writer, connections = _writer(path, topics)
    try:
        for part in parts:
            for storage in sorted(part.glob('*.mcap')):
                with open(storage, 'rb') as fh:
                    for _, channel, message in make_reader(fh).iter_messages():
                        writer.write(connections[channel.topic], message.log_time,
                                     message.data)
    finally:
        writer.close()


def _set_distro(path):
    """Set ``ros_distro: jazzy`` (rosbags writes ``ros_distro: rosbags``)."""
    meta = os.path.join(path, 'metadata.yaml')
    with open(meta, encoding='utf-8') as fh:
        data = yaml.safe_load(fh)
    data['rosbag2_bagfile_information']['ros_distro'] = ROS_DISTRO
    tmp = meta + '.tmp'
    with open(tmp, 'w', encoding='utf-8') as fh:
        yaml.safe_dump(data, fh, sort_keys=False)
    os.replace(tmp, meta)


def recover_bag(path):
    """
    After a crash: the bag at ``path`` from its complete parts, if it was never closed.

    Returns True if it rebuilt one.
    """
    parts_dir = path + '.parts'
    if os.path.isdir(parts_dir) and not os.path.exists(path):
        merge(parts_dir, path)
        return True
    return False
