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

"""The `pose` law among a map's obstacles: routes, docking beside a wall, refusals (math S4.5)."""
import subprocess
import sys

from formation_control.core import params
from formation_control.sim import simulator
import numpy as np
from PIL import Image
import pytest
import yaml

PILLARS = 'config/maps/pillars.yaml'


def wall_map_file(tmp_path):
    """Write a 12 x 12 m map from (-6, -6) at 5 cm, a 4 m wall from (-2, 1.9) to (2, 2.1)."""
    image = np.full((240, 240), 254, dtype=np.uint8)
    y = 6.0 - (np.arange(240) + 0.5) * 0.05                      # row centres, top first
    x = -6.0 + (np.arange(240) + 0.5) * 0.05
    rows, cols = (np.abs(y - 2.0) <= 0.1), (np.abs(x) <= 2.0)
    image[np.ix_(rows, cols)] = 0
    Image.fromarray(image).save(tmp_path / 'wall.pgm')
    meta = {'image': 'wall.pgm', 'resolution': 0.05, 'origin': [-6.0, -6.0, 0.0],
            'occupied_thresh': 0.65, 'free_thresh': 0.196, 'negate': 0}
    (tmp_path / 'wall.yaml').write_text(yaml.safe_dump(meta))
    return str(tmp_path / 'wall.yaml')


def two_robots(map_file, goal, start, duration=40.0):
    """Robot 0 from ``start`` to ``goal``; robot 1 parked far off at its own goal."""
    return params.validate({'map': map_file, 'duration': duration, 'num_robots': 2,
                            'formation': 'poses', 'formation_poses': [*goal, -5.0, -5.0, 0.0],
                            'initial_poses': [*start, -5.0, -5.0, 0.0]})


def test_a_robot_docks_beside_a_wall_after_driving_round_it(tmp_path):
    """The goal lies behind the wall from the start, 1.2 m from it, heading along it."""
    cfg = two_robots(wall_map_file(tmp_path), goal=(1.0, 3.3, np.pi), start=(0.0, 0.0, 0.0))
    summary = simulator.run(cfg)
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['min_obstacle_clearance'] >= 0.5


def test_the_pillars_scenario_converges_clear_of_every_obstacle():
    summary = simulator.run(params.validate({'map': PILLARS, 'duration': 90.0}))
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['min_obstacle_clearance'] > 0.1


def test_a_law_blind_to_the_map_is_held_at_the_obstacles():
    """The same run with the map given to the safety filter only: some robots never arrive."""
    sim = simulator.Simulation(params.validate({'map': PILLARS, 'duration': 90.0}))
    sim.loop.law.obstacles = None                 # the law blind to the map, the filter not
    sim.loop.set_goals(sim.goals)
    for k in range(sim.steps):
        sim.step(k)
    assert sim.min_clearance > 0.1
    assert np.hypot(*(sim.loop.poses[:, :2] - sim.goals[:, :2]).T).max() > 1.0


@pytest.mark.parametrize('goal, needle', [
    ((3.54, 3.54, 0.0), "robot 0's goal (3.54, 3.54, 0.00) is 0.00 m from an obstacle"),
    ((0.0, 6.8, 0.0), 'closer than bump_a (1 m)'),
])
def test_a_goal_the_map_leaves_no_room_at_is_refused_at_start(goal, needle):
    cfg = two_robots(PILLARS, goal=goal, start=(0.0, 0.0, 0.0))
    with pytest.raises(params.ConfigError, match=needle.replace('(', r'\(').replace(')', r'\)')):
        simulator.Simulation(cfg)


def test_formation_sim_refuses_it_with_one_line_and_exit_2(tmp_path):
    config = tmp_path / 'goals.yaml'
    config.write_text(yaml.safe_dump({'num_robots': 2, 'formation': 'poses',
                                      'formation_poses': [3.54, 3.54, 0.0, -5.0, -5.0, 0.0]}))
    out = tmp_path / 'run'
    run = subprocess.run([sys.executable, '-m', 'formation_control.sim.cli', '--map', PILLARS,
                          '--config', str(config), '--out', str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "robot 0's goal" in lines[0] and PILLARS in lines[0], lines
    assert not out.exists()
