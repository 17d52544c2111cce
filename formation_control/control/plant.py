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
What an agent's robots are (math S1.1): the plant contract and its parts free of ROS.

A plant is what a team's control loop drives: the robots' own bicycles, integrated in the
process (ros/agent/plant.py InternalPlant), or robots outside it behind odometry and velocity
commands (ExternalPlant). The contract LocalTeam drives either through:

- ``sample(now)`` brings the loop's state to ``now`` and returns which robots' poses are
  current, (K,) bool;
- ``command(u, now=None)`` takes the inputs (K, 2) (V, omega) chosen at that sample;
- ``known`` (K,) bool: whose pose has ever been known;
- ``odometry_age(now)``: each robot's odometry age [s], (K,), or None without odometry;
- ``close()`` stops the robots and says what went wrong over the run.

``now`` is the node's time (an rclpy Time). The parts here take it in nanoseconds.
"""
import numpy as np

from ..core import twist


class Plant:
    """The contract (above): what every plant offers LocalTeam."""

    known = None

    def sample(self, now):
        """Bring the loop's state to ``now``; return which robots' poses are current."""
        raise NotImplementedError

    def command(self, u, now=None):
        """Take the inputs (K, 2) chosen at the sample ``now``."""
        raise NotImplementedError

    def odometry_age(self, now):
        """Return each robot's odometry age [s] (K,); None: a plant without odometry."""
        return None

    def close(self):
        """Stop the robots; say what went wrong over the run."""


class HeldInput:
    """
    How long an input was held, tick to tick; a tick later than ``horizon`` H is late.

    The loop holds an input for H at most (math S4.4), the car then stands still: ``late``
    counts such ticks, ``longest`` [s] is the longest interval.
    """

    def __init__(self, horizon):
        self.horizon, self.last = horizon, None
        self.late, self.longest = 0, 0.0

    def interval(self, now):
        """Return the seconds since the last tick at ``now`` [ns] (0 at the first)."""
        last, self.last = self.last, now
        if last is None:
            return 0.0
        dt = (now - last) * 1e-9
        if dt > self.horizon:
            self.late += 1
            self.longest = max(self.longest, dt)
        return max(dt, 0.0)


class OdometryEstimate:
    """
    Each of K robots' state from its odometry (M1b), between samples moved by its command.

    ``blend`` the share of each new odometry in the estimate (odom_blend; 1: the odometry
    as it is; the first one is taken whole). ``pose`` (K, 3), ``speed`` (K,) the newest
    odometry; ``known`` whose odometry came at least once.
    """

    def __init__(self, k, blend):
        self.blend = blend
        self.pose, self.speed = np.zeros((k, 3)), np.zeros(k)   # speed: twist.linear.x (M1c)
        self.received = np.zeros(k, dtype=np.int64)             # odometry messages so far
        self.used = np.zeros(k, dtype=np.int64)                 # ... of them blended in
        self.known = np.zeros(k, dtype=bool)
        self.last_sample, self.last_u = None, np.zeros((k, 2))

    def heard(self, row, pose, speed):
        """Take robot ``row``'s odometry: ``pose`` (3,), ``speed`` [m/s] or None (unknown)."""
        self.pose[row] = pose
        self.speed[row] = self.speed[row] if speed is None else speed
        self.received[row] += 1

    def sample(self, loop, now, current, moving):
        """
        Bring ``loop``'s state to ``now`` [ns]: held commands, then each new odometry blended.

        ``current`` (K,) bool: whose odometry is current; ``moving`` (K,) bool: who drove its
        last command (the others stood still).
        """
        if self.last_sample is not None and self.blend < 1.0:
            held = (now - self.last_sample) * 1e-9
            if held > 0.0:
                # the steering is already the commanded one (command()): hold it
                speed = np.where(moving, self.last_u[:, 0], 0.0)
                loop.advance(np.column_stack([speed, np.zeros_like(speed)]), held)
        self.last_sample = now
        q = loop.state
        new = current & (self.received != self.used)
        self.used = np.where(new, self.received, self.used)
        gain = np.where(self.known, self.blend, 1.0)
        loop.state = np.where(new[:, None], np.column_stack(
            [twist.blend(q, self.pose, gain), q[:, 3], self.speed]), q)
        self.known |= current

    def command(self, loop, u, moving):
        """
        Return the twists (V, w_z) (K,) each of the inputs ``u`` (K, 2) asks for (M1a).

        Zero for a robot not ``moving`` (its odometry is not current); the loop's steering
        becomes the one reached by the end of the period.
        """
        cfg, q = loop.cfg, loop.state
        u = np.where(moving[:, None], u, 0.0)
        self.last_u = u
        w_z, q[:, 3] = twist.command(u, q[:, 3], cfg.period, cfg.wheelbase, cfg.max_steering)
        return u[:, 0], w_z
