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
The supervisor's samples of the team, free of ROS: the measures, the figures' trajectories.

Each sample goes to the Metrics (metrics.py), to the histories the figures are drawn from
and to the run folder's CSVs (RunRecords). Under lockstep the samples are the world's steps,
assembled from every robot's odometry of one stamp; the first step at or after each
1 / record_rate_hz is taken.
"""
import math

import numpy as np

from ...core.metrics import Metrics, SlotErrors
from ...sim.recording import History


class TeamSampler:
    """
    Samples of ``cfg``'s team with ``goals`` (N, 3) among ``obstacles``, into ``records``.

    ``record_rate_hz``: how often a sample is taken; ``path`` a moving formation
    (FormationPath, offsets (N, 2)) or None: its slot errors are measured too (SlotErrors).
    """

    def __init__(self, cfg, goals, obstacles, records, record_rate_hz, path=None):
        n, self.records = cfg.num_robots, records
        self.car = (cfg.turning_radius, cfg.gain_c)
        self.metrics = Metrics(goals, obstacles, self.car, body=cfg.body,
                               collision_distance=cfg.collision_distance)
        self.set_goals(goals, path)
        size = round(cfg.duration * record_rate_hz) + 1
        self.history, self.intruder_history = History(size), History(size)
        self.rate_hz, self.steps_per_record = cfg.rate_hz, cfg.rate_hz / record_rate_hz
        self.step_poses, self.step_stamps = np.full((n, 3), np.nan), np.full(n, -1, np.int64)
        self.last_step = -1                  # the stamp [ns] of the last complete step

    def take(self, t, poses, intruders=(), stamped=None):
        """
        Take the team's ``poses`` (N, 3) at run time ``t`` [s].

        ``intruders``: each intruder's last pose (x, y, theta), or None if not heard yet;
        ``stamped`` (N, 3): rows (t_i, x_i, y_i), where each robot was at its own time t_i
        (its telemetry), or None: a moving formation's slot errors are taken there, each
        robot against its slot at t_i (a pose heard 20 ms late at 0.5 m/s is 1 cm off).
        """
        self.metrics.observe(t, poses)
        if self.path is not None and self.path[0].moving(t):
            self.slot_errors.observe(t, *self._slot_pairs(t, poses, stamped))
        heard = [p for p in intruders if p is not None]
        if heard:
            self.metrics.observe_intruders(poses, np.array(heard))
        self.history.add(t, poses)
        if len(intruders):        # an intruder not yet heard: NaN (not drawn)
            self.intruder_history.add(t, np.array([p or (np.nan,) * 3 for p in intruders]))
        self.records.sample(t, poses, *self.metrics.final)      # the goal errors of observe

    def _slot_pairs(self, t, poses, stamped):
        """Return the positions (N, 2) and their slots (N, 2) the slot errors compare."""
        path, offsets = self.path
        if stamped is None:
            return poses[:, :2], path.slots(t, offsets)[0][:, :2]
        slots = [path.slots(t_i, offsets)[0][i, :2] for i, t_i in enumerate(stamped[:, 0])]
        return stamped[:, 1:], np.array(slots)

    def set_goals(self, goals, path=None):
        """
        Measure afresh against new ``goals`` and ``path`` (as __init__'s).

        With a path no path efficiency: the shortest car path bounds a drive to fixed goals.
        """
        self.metrics.set_goals(goals)
        self.metrics.car = self.car if path is None else None
        self.path, self.slot_errors = path, SlotErrors(len(goals))

    def measures(self):
        """Return the Metrics' summary, with a path its formation_error too."""
        summary = self.metrics.summary()
        if self.path is not None:
            summary['formation_error'] = self.slot_errors.summary()
        return summary

    def trace(self, t, error):
        """Return the figures' SlotTrace at the history's times ``t``, None without a path."""
        if self.path is None:
            return None
        from ...sim.figures import SlotTrace      # matplotlib: only where figures are drawn
        return SlotTrace.of(*self.path, t, self.slot_errors.errors(), error)

    def odometry(self, i, pose, stamp):
        """
        Lockstep: take robot i's odometry ``pose`` of the step at ``stamp`` [ns].

        Return True when that completes a step newer than the last (then ``last_step``).
        """
        self.step_poses[i], self.step_stamps[i] = pose, stamp
        first = self.step_stamps[0]
        if first > self.last_step and np.all(self.step_stamps == first):
            self.last_step = first
            return True
        return False

    def step_due(self, start):
        """
        Lockstep: return (run time, poses) of the last step if it is sampled, else None.

        ``start`` [ns]: the stamp the run began at.
        """
        steps = round((self.last_step - start) * 1e-9 * self.rate_hz)
        if math.floor(steps / self.steps_per_record + 1e-9) > \
                math.floor((steps - 1) / self.steps_per_record + 1e-9):
            return steps / self.rate_hz, self.step_poses.copy()
        return None
