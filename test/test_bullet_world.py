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

"""The bullet engine: pybullet's racecar driven through the twist contract."""
from formation_control.control.bullet_world import BulletWorld
from formation_control.control.loop import ControlLoop
from formation_control.core import formations, params, scenario, twist
from formation_control.core.metrics import goal_errors, within_tolerance
from formation_control.core.neighbours import sense
import numpy as np
import pytest

RACECAR = 'config/racecar.yaml'


def test_a_straight_twist_drives_the_racecar_at_its_speed_and_a_turn_turns_it():
    cfg = params.load(RACECAR, {'num_robots': 2})
    world = BulletWorld(cfg, np.array([[0.0, 0.0, 0.0], [0.0, 3.0, 0.0]]))
    for _ in range(100):                                # 2 s at 1 m/s, ramped at 4 m/s^2
        world.command(0, 1.0, 0.0)
        world.step(cfg.period)
    pose, speed = world.odometry()
    assert speed[0, 0] == pytest.approx(1.0, abs=0.05)
    assert pose[0, 0] == pytest.approx(2.0 - 0.5 * 1.0 / 4.0, abs=0.15)  # the ramp lags
    np.testing.assert_allclose(pose[1], [0.0, 3.0, 0.0], atol=1e-3)      # no command: parked
    for _ in range(50):                                 # phi = 0.4 rad to the left
        world.command(0, 1.0, twist.yaw_rate(1.0, 0.4, cfg.wheelbase))
        world.step(cfg.period)
    pose, speed = world.odometry()
    assert speed[0, 1] == pytest.approx(np.tan(0.4) / cfg.wheelbase, rel=0.15)
    assert pose[0, 2] > 1.0 and world.contacts() == []
    world.close()


def test_two_racecars_driven_into_each_other_touch_in_pybullet():
    cfg = params.load(RACECAR, {'num_robots': 2})
    world = BulletWorld(cfg, np.array([[0.0, 0.0, 0.0], [1.5, 0.0, np.pi]]))
    touched = []
    for _ in range(100):
        for i in range(2):
            world.command(i, 1.0, 0.0)
        world.step(cfg.period)
        touched += world.contacts()
    assert (0, 1) in touched
    world.close()


def test_a_team_on_the_bullet_engine_docks_without_a_contact():
    """
    Three racecars behind twists dock on the physics, no contact, the margin kept.

    Their agents' loops (plant: external), odometry from the physics: every car within
    1 cm / 1 deg of its goal, no contact in pybullet's own points, and no body gap (M19)
    of the true poses below the safety margin.
    """
    cfg = params.load(RACECAR, {'num_robots': 3, 'plant': 'external', 'seed': 0})
    starts, goals = scenario.from_config(cfg), formations.make(cfg)
    loop, world = ControlLoop(cfg, starts, goals), BulletWorld(cfg, starts)
    contacts, least, docked = set(), np.inf, False
    i, j = np.triu_indices(3, 1)
    for k in range(int(30.0 * cfg.rate_hz)):
        pose, speed = world.odometry()
        turn = np.angle(np.exp(1j * (pose[:, 2] - loop.state[:, 2])))
        loop.state = np.column_stack([pose[:, :2], loop.state[:, 2] + turn, loop.state[:, 3],
                                      speed[:, 0]])
        u = loop.control(k * cfg.period, sense(loop.poses, cfg.sensing_radius, goals,
                                               speeds=speed[:, 0]))
        w_z, loop.state[:, 3] = twist.command(u, loop.state[:, 3], cfg.period, cfg.wheelbase,
                                              cfg.max_steering)
        for r in range(3):
            world.command(r, u[r, 0], w_z[r])
        world.step(cfg.period)
        contacts.update(world.contacts())
        truth = world.true_poses()
        least = min(least, cfg.body.gaps(truth[i], truth[j]).min())
        docked = bool(within_tolerance(*goal_errors(truth, goals)).all())
    world.close()
    assert docked and not contacts
    assert least >= cfg.safety_margin
