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
The world of `formation-world`: every car of a team, driven by velocity commands.

Each car is the project's bicycle (eq. 23, ``models.Car``, the simulator's flow) behind the
interface a real car-like robot offers: a twist command (v, w_z) in, odometry out. The
steering is a servo that reaches the angle a twist asks for (M1a) at the rate bound c, within
one period if it can; at standstill the twist cannot steer and the wheels stay. A command
applies ``latency`` seconds after it was sent (its stamp) and is driven for at most
``timeout`` seconds more, by default the hold horizon H the safety filter allows for (S4.4);
then the car stops. The odometry's pose carries seeded Gaussian noise. With acceleration limits
(max_acceleration, max_deceleration) the speed ramps to the command at those rates (M1c).

Shapes: N cars; states (N, 5) x, y, theta, phi, v; commands (N, 2) v, w_z.
"""
import collections

import numpy as np

from ..core import models, twist


class CommandQueue:
    """
    Each car's twists as a driver takes them: each applies ``latency`` s after its stamp.

    A car gets zero over a step that would end more than ``timeout`` (plus the latency) after
    its newest command's stamp (ros2_control's cmd_vel_timeout on a TwistStamped); a
    ``timeout`` of 0 is the team's hold horizon H (math S4.4).
    """

    def __init__(self, cfg, n, latency, timeout):
        self.latency, self.timeout = latency, timeout or cfg.hold_horizon
        self.pending = [collections.deque() for _ in range(n)]
        self.active = np.zeros((n, 2))               # the commands being applied
        self.active_since = np.full(n, -np.inf)

    def put(self, i, v, w_z, stamp):
        """Take car i's twist (v, w_z), sent at ``stamp`` [s]."""
        self.pending[i].append((stamp, float(v), float(w_z)))

    def due(self, now, period):
        """Return the commands (N, 2) v, w_z to drive from ``now`` for ``period`` s."""
        for i, queue in enumerate(self.pending):
            while queue and queue[0][0] + self.latency <= now + 1e-9:    # 1 ns: stamps
                stamp, v, w_z = queue.popleft()
                self.active[i] = v, w_z
                self.active_since[i] = stamp
        stale = now + period - self.active_since > self.timeout + self.latency + 1e-9
        return np.where(stale[:, None], 0.0, self.active)


class Engine:
    """What every world engine shares: ``commands`` (a CommandQueue) and ``time`` [s]."""

    def command(self, i, v, w_z, stamp=None):
        """Take car i's twist (v, w_z), sent at ``stamp`` (default the world's time)."""
        self.commands.put(i, v, w_z, self.time if stamp is None else stamp)


class World(Engine):
    """
    N cars at ``poses`` (N, 3), stepped by ``period`` seconds: the kinematic engine.

    The contract of a world engine (this one, bullet_world.BulletWorld): ``command(i, v,
    w_z, stamp=None)``, ``step(period)``, ``odometry()`` -> (poses (N, 3), speeds (N, 2) v,
    w_z), ``true_poses()`` (N, 3), ``time``.
    """

    def __init__(self, cfg, poses, latency=0.0, timeout=0.0, noise=(0.0, 0.0), seed=0):
        self.cfg = cfg
        self.model = models.Car(cfg.wheelbase, cfg.max_steering, *cfg.acceleration_limits)
        self.state = self.model.initial(poses)
        self.time = 0.0
        self.noise = noise                             # (sigma position [m], sigma yaw [rad])
        self.rng = np.random.default_rng(seed)
        self.commands = CommandQueue(cfg, len(self.state), latency, timeout)
        self.speed = np.zeros((len(self.state), 2))    # v, w_z over the last step

    def step(self, period):
        """Advance every car ``period`` seconds under its due command."""
        cfg, q = self.cfg, self.state
        cmd = self.commands.due(self.time, period)
        phi = twist.steering(cmd[:, 0], cmd[:, 1], cfg.wheelbase, q[:, 3], twist.STANDSTILL)
        phi = np.clip(phi, -cfg.max_steering, cfg.max_steering)
        omega = np.clip((phi - q[:, 3]) / period, -cfg.gain_c, cfg.gain_c)
        u = np.column_stack([cmd[:, 0], omega])
        self.state = self.model.advance(q, u, period, cfg.integration_step)
        v = self.model.speed(self.state)
        self.speed = np.column_stack([v, twist.yaw_rate(v, self.state[:, 3], cfg.wheelbase)])
        self.time += period

    def true_poses(self):
        """Return the cars' poses (N, 3) without odometry noise, theta in (-pi, pi]."""
        return self.model.pose(self.state)

    def odometry(self):
        """Return the noisy poses (N, 3), x, y, yaw in (-pi, pi], and the speeds (N, 2)."""
        return noisy(self.true_poses(), self.noise, self.rng), self.speed


def noisy(pose, noise, rng):
    """Return ``pose`` (N, 3) with Gaussian noise (sigma position [m], sigma yaw [rad])."""
    sigma_xy, sigma_th = noise
    if sigma_xy or sigma_th:
        pose = pose + rng.normal(0.0, 1.0, pose.shape) * [sigma_xy, sigma_xy, sigma_th]
        pose[:, 2] = np.angle(np.exp(1j * pose[:, 2]))
    return pose
