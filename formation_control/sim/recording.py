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

"""Streaming records of a run: the trajectory CSV and a decimated history for figures."""
import csv

import numpy as np

TRAJECTORY_COLUMNS = ('t', 'robot', 'x', 'y', 'theta', 'phi', 'v', 'omega')


# one trajectory row: t, robot, then x, y, theta, phi, v, omega
ROW_FORMAT = '%.4f,%d,' + ','.join(['%.9f'] * 6) + '\n'


class TrajectoryWriter:
    """Writes one row per robot per control step, flushed per step."""

    def __init__(self, path):
        self.fh = open(path, 'w', newline='', encoding='utf-8')
        self.fh.write(','.join(TRAJECTORY_COLUMNS) + '\n')

    def write(self, t, poses, phi, u):
        """Write the rows of one step: poses (N, 3), phi (N,), u (N, 2) at time t."""
        n = len(poses)
        block = np.empty((n, len(TRAJECTORY_COLUMNS)))
        block[:, 0], block[:, 1] = t, np.arange(n)
        block[:, 2:5], block[:, 5], block[:, 6:] = poses[:, :3], phi, u
        self.fh.write((ROW_FORMAT * n) % tuple(block.ravel().tolist()))
        self.fh.flush()

    def close(self):
        self.fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read_trajectory(path):
    """(t (T,), poses (T, N, 3), phi (T, N), u (T, N, 2)) from a trajectory CSV."""
    with open(path, encoding='utf-8') as fh:
        header = next(csv.reader(fh))
    if tuple(header) != TRAJECTORY_COLUMNS:
        raise ValueError(f'{path}: columns {header}, expected {TRAJECTORY_COLUMNS}')
    data = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2)
    n = int(data[:, 1].max()) + 1
    data = data.reshape(-1, n, len(TRAJECTORY_COLUMNS))
    return data[:, 0, 0], data[:, :, 2:5], data[:, :, 5], data[:, :, 6:8]


class History:
    """Poses at most every ``stride``-th sample, enough for the figures, bounded in memory."""

    def __init__(self, expected_samples, max_samples=1500):
        self.stride = max(1, -(-expected_samples // max_samples))
        self.count = 0
        self.t, self.poses = [], []

    def add(self, t, poses):
        if self.count % self.stride == 0:
            self.t.append(t)
            self.poses.append(np.array(poses[:, :3], dtype=float))
        self.count += 1

    def arrays(self):
        return np.asarray(self.t), np.asarray(self.poses)
