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

"""TRACK (M25): a car on its moving slot, capture, a path changed or heard late."""
import math

from formation_control.control.loop import ControlLoop
from formation_control.controllers.pose.barrier import Barrier
from formation_control.controllers.slot_tracking import SlotTracker
from formation_control.core import params
from formation_control.core.formation_path import FormationPath
from formation_control.core.neighbours import sense
import numpy as np
import pytest

STRAIGHT = [0.0, 0.0, 200.0, 0.0]
OFFSETS = np.array([[0.0, 2.0], [0.0, -2.0]])


def config(**over):
    return params.validate({'num_robots': 2, **over})


def tracker(cfg):
    return SlotTracker(cfg, Barrier(cfg.bump, cfg.obstacle_bump, cfg.body, cfg.wheelbase))


def alone(q):
    """Neighbours of robots too far apart to sense one another."""
    return sense(q, 2.0)


def test_on_its_slot_a_car_drives_the_slots_speed_and_curvature():
    """With e = 0: V = v_r and phi_d = atan(d k_r), the steering it has, so omega = 0."""
    cfg = config()
    slots = np.array([[0.0, 0.0, 0.3], [50.0, 0.0, -1.0]])
    speeds, rates = np.array([0.8, 1.2]), np.array([0.8 / 15.0, -1.2 / 20.0])
    phi = np.arctan(cfg.wheelbase * rates / speeds)
    q = np.column_stack([slots, phi])
    u = tracker(cfg)(q, slots, speeds, rates, alone(q))
    assert u[:, 0] == pytest.approx(speeds, abs=1e-12)
    assert u[:, 1] == pytest.approx(0.0, abs=1e-12)


def test_inputs_are_bounded_and_a_car_behind_its_slot_drives_on():
    rng = np.random.default_rng(4)
    cfg = config()
    law = tracker(cfg)
    for _ in range(50):
        q = np.column_stack([rng.uniform(-20, 20, (2, 2)) + [[0, 0], [100, 0]],
                             rng.uniform(-math.pi, math.pi, 2), rng.uniform(-0.55, 0.55, 2)])
        slots = np.column_stack([rng.uniform(-20, 20, (2, 2)) + [[0, 0], [100, 0]],
                                 rng.uniform(-math.pi, math.pi, 2)])
        speeds = rng.uniform(0.0, 1.6, 2)
        u = law(q, slots, speeds, rng.uniform(-0.3, 0.3, 2) * speeds, alone(q))
        assert np.all(np.isfinite(u)) and np.all(np.abs(u) <= cfg.gain_c)
    # the slot 3 m ahead on the car's heading: faster than the slot
    q = np.array([[0.0, 0.0, 0.0, 0.0], [100.0, 0.0, 0.0, 0.0]])
    slots = np.array([[3.0, 0.0, 0.0], [97.5, 0.0, 0.0]])
    u = law(q, slots, np.array([0.5, 0.5]), np.zeros(2), alone(q))
    assert u[0, 0] > 1.0 and u[1, 0] < 0.0          # ... and the one ahead backs to it
    # the slot 0.3 m to the left, the car on its heading: it steers left, k_n l tanh(0.3 / l)
    slots = np.array([[0.0, 0.3, 0.0], [100.0, -0.3, 0.0]])
    u = law(q, slots, np.array([0.5, 0.5]), np.zeros(2), alone(q))
    g = law.gains
    phi_d = np.arctan(cfg.wheelbase * g.k_n * g.reach * np.tanh(0.3 / g.reach))
    steer = cfg.gain_c * np.tanh(g.k_phi * phi_d)
    assert u[:, 1] == pytest.approx([steer, -steer], rel=1e-9)


def drive(loop, cfg, start, end):
    """Run ``loop`` from ``start`` to ``end`` [s]; return the largest |V| seen."""
    top = 0.0
    for k in range(round((end - start) * cfg.rate_hz)):
        u = loop.control(start + k * cfg.period, sense(loop.poses, cfg.sensing_radius))
        loop.advance(u)
        top = max(top, float(np.abs(u[:, 0]).max()))
    return top


def slot_errors(loop, t):
    slots = loop.path.slots(t, loop.offsets)[0]
    return np.hypot(*(loop.poses[:, :2] - slots[:, :2]).T)


def test_a_car_starting_behind_and_facing_away_captures_its_slot():
    cfg = config()
    path = FormationPath.of(STRAIGHT, 0.8)
    loop = ControlLoop(cfg, np.array([[-6.0, 5.0, math.pi], [-8.0, -4.0, 2.0]]))
    loop.set_path(path, OFFSETS)
    top = drive(loop, cfg, 0.0, 40.0)
    assert slot_errors(loop, 40.0).max() < 0.02 and top <= cfg.gain_c
    assert loop.phase == 'moving'


def test_a_path_given_late_or_changed_is_followed_from_where_the_team_is():
    """An agent hears the path 20 s after its start; then the path turns elsewhere."""
    cfg = config()
    loop = ControlLoop(cfg, np.array([[0.0, 2.0, 0.0], [0.0, -2.0, 0.0]]))
    loop.set_path(FormationPath.of(STRAIGHT, 0.5, start=-20.0), OFFSETS)   # 10 m on
    drive(loop, cfg, 0.0, 30.0)
    assert slot_errors(loop, 30.0).max() < 0.02
    x = float(loop.poses[:, 0].mean())
    turned = FormationPath.of([x, 0.0, x + 20.0, 0.0, x + 20.0, -60.0], 0.5, start=30.0)
    loop.set_path(turned, OFFSETS)
    drive(loop, cfg, 30.0, 110.0)
    assert slot_errors(loop, 110.0).max() < 0.02
    assert loop.poses[:, 1].max() < -15.0 and loop.phase == 'moving'


def test_at_the_paths_end_the_team_docks_at_its_last_slots():
    cfg = config()
    path = FormationPath.of([0.0, 0.0, 12.0, 0.0], 0.8, start=2.0)
    loop = ControlLoop(cfg, np.array([[0.0, 2.0, 0.0], [0.0, -2.0, 0.0]]))
    loop.set_path(path, OFFSETS)
    drive(loop, cfg, 0.0, 1.0)
    assert loop.phase == 'before' and np.allclose(loop.goals, path.slots(2.0, OFFSETS)[0])
    drive(loop, cfg, 1.0, 40.0)
    assert loop.phase == 'end'
    assert np.allclose(loop.goals, path.end_slots(OFFSETS))
    errors = np.hypot(*(loop.poses[:, :2] - loop.goals[:, :2]).T)
    turns = np.degrees(np.abs(loop.poses[:, 2] - loop.goals[:, 2]))
    assert errors.max() < 0.01 and turns.max() < 1.0
