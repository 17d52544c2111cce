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
The bullet engine of `formation-world`: pybullet's racecar, a physics car nobody here wrote.

Each car is ``pybullet_data/racecar/racecar.urdf`` (base_link at the rear axle's centre,
wheelbase 0.325 m, wheel radius 0.05 m) on a plane, driven as a real Ackermann driver
drives it: the twist's steering angle (M1a) becomes the two front hinges' Ackermann angles,
tan(delta_l,r) = d / (R -+ w / 2) with R = d / tan(phi) and w the hinges' track, each
reached at the rate bound c; the speed, ramped at the team's acceleration limits (M1c, as
a velocity smoother does), becomes each wheel's angular velocity for its own turning
radius, within the joint's force limit. Odometry is the physics state: the base's x, y
and yaw, its speed along its heading and its yaw rate. Nothing of the project's car model
is used: the physics decides where the car goes.

Ground truth: ``contacts()`` lists the pairs of cars whose bodies touch (pybullet's own
contact points). The engine has the kinematic world's contract (control/world.py). Needs the
``physics`` extra (pybullet).
"""
import math

import numpy as np

from .world import CommandQueue, Engine, noisy
from ..core import acceleration, twist
from ..core.params import ConfigError

STEP = 1.0 / 240.0          # s: pybullet's time step
SETTLE = 0.5                # s: the cars settle on their wheels before time 0
REAR, FRONT, HINGES = (2, 3), (5, 7), (4, 6)       # the URDF's joints (left, right)
WHEEL_RADIUS = 0.05


class BulletWorld(Engine):
    """N racecars at ``poses`` (N, 3) in pybullet (DIRECT), stepped by ``period`` seconds."""

    def __init__(self, cfg, poses, latency=0.0, timeout=0.0, noise=(0.0, 0.0), seed=0):
        try:
            import pybullet
            import pybullet_data
        except ImportError:
            raise ConfigError("parameter 'engine' = 'bullet' needs pybullet: pip install "
                              '".[physics]" (or pip install pybullet)') from None
        self.bullet, self.cfg = pybullet, cfg
        self.client = pybullet.connect(pybullet.DIRECT)
        pybullet.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
        pybullet.setGravity(0.0, 0.0, -9.81, physicsClientId=self.client)
        pybullet.setTimeStep(STEP, physicsClientId=self.client)
        pybullet.loadURDF('plane.urdf', physicsClientId=self.client)
        self.cars = [pybullet.loadURDF(
            'racecar/racecar.urdf', [float(x), float(y), 0.05],
            pybullet.getQuaternionFromEuler([0.0, 0.0, float(th)]), physicsClientId=self.client)
            for x, y, th in np.asarray(poses, dtype=float)]
        self.track = self._hinge_track()
        self.force = {j: pybullet.getJointInfo(self.cars[0], j, physicsClientId=self.client)[10]
                      for j in REAR + FRONT + HINGES}      # the URDF's force limits [N m]
        self.commands = CommandQueue(cfg, len(self.cars), latency, timeout)
        self.phi = np.zeros(len(self.cars))          # the steering the twists asked for
        self.driver_speed = np.zeros(len(self.cars))  # the ramped speed sent to the wheels
        self.noise, self.rng = noise, np.random.default_rng(seed)
        self.time = 0.0
        self._advance(SETTLE)
        self.time = 0.0

    def _hinge_track(self):
        """Return the distance [m] between the two steering hinges (the URDF's)."""
        left, right = (self.bullet.getLinkState(self.cars[0], j, physicsClientId=self.client)[0]
                       for j in HINGES)
        return math.hypot(left[0] - right[0], left[1] - right[1])

    def step(self, period):
        """Advance every car ``period`` seconds under its due command."""
        cfg = self.cfg
        cmd = self.commands.due(self.time, period)
        self.phi = np.clip(twist.steering(cmd[:, 0], cmd[:, 1], cfg.wheelbase, self.phi,
                                          twist.STANDSTILL), -cfg.max_steering, cfg.max_steering)
        accel, decel = cfg.acceleration_limits
        self.driver_speed, _, _ = acceleration.ramp(self.driver_speed, cmd[:, 0], period, accel,
                                                    decel)
        for car, v, phi in zip(self.cars, self.driver_speed, self.phi):
            self._drive(car, v, phi)
        self._advance(period)

    def _drive(self, car, v, phi):
        """Ackermann steering angles and per-wheel speeds for speed ``v`` and angle ``phi``."""
        b, d, w = self.bullet, self.cfg.wheelbase, self.track
        radius = d / math.tan(phi) if abs(phi) > 1e-9 else math.inf      # + to the left
        for joint, side in zip(HINGES, (-1.0, 1.0)):
            angle = math.atan(d / (radius + side * w / 2.0)) if math.isfinite(radius) else 0.0
            b.setJointMotorControl2(car, joint, b.POSITION_CONTROL, targetPosition=angle,
                                    maxVelocity=self.cfg.gain_c, force=self.force[joint],
                                    physicsClientId=self.client)
        for joints, forward in ((REAR, 0.0), (FRONT, d)):
            for joint, side in zip(joints, (-1.0, 1.0)):
                scale = (1.0 if not math.isfinite(radius) else
                         math.hypot(forward, radius + side * w / 2.0) / abs(radius))
                b.setJointMotorControl2(car, joint, b.VELOCITY_CONTROL,
                                        targetVelocity=v * scale / WHEEL_RADIUS,
                                        force=self.force[joint], physicsClientId=self.client)

    def _advance(self, period):
        for _ in range(max(1, round(period / STEP))):
            self.bullet.stepSimulation(physicsClientId=self.client)
        self.time += period

    def true_poses(self):
        """Return each base_link's x, y and yaw (N, 3), from the physics state."""
        b = self.bullet
        out = []
        for car in self.cars:
            (x, y, _), q = b.getBasePositionAndOrientation(car, physicsClientId=self.client)
            out.append((x, y, float(twist.yaw_from_quaternion(*q))))
        return np.array(out)

    def odometry(self):
        """Return the noisy poses (N, 3) and the speeds (N, 2): v along the heading, yaw rate."""
        poses = self.true_poses()
        speeds = []
        for car, th in zip(self.cars, poses[:, 2]):
            (vx, vy, _), (_, _, wz) = self.bullet.getBaseVelocity(car, physicsClientId=self.client)
            speeds.append((vx * math.cos(th) + vy * math.sin(th), wz))
        return noisy(poses, self.noise, self.rng), np.array(speeds)

    def contacts(self):
        """Return the pairs (i, j), i < j, of cars whose bodies touch now (pybullet's contacts)."""
        b = self.bullet
        return [(i, j) for i in range(len(self.cars)) for j in range(i + 1, len(self.cars))
                if b.getContactPoints(self.cars[i], self.cars[j], physicsClientId=self.client)]

    def close(self):
        self.bullet.disconnect(physicsClientId=self.client)
