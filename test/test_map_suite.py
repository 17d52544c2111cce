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


"""The map suite (benchmarks/maps.py): each family draws a usable map; a closed one is refused."""
import importlib.util
from pathlib import Path

from formation_control.core import formations, params
from formation_control.core.occupancy_map import OccupancyMap
from formation_control.sim.simulator import Simulation
import numpy as np
import pytest

SPEC = importlib.util.spec_from_file_location(
    'maps', Path(__file__).resolve().parents[1] / 'benchmarks' / 'maps.py')
maps = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(maps)
BASE = params.validate({'duration': 90.0})


@pytest.mark.parametrize('family', maps.FAMILIES)
def test_each_family_draws_a_map_the_project_accepts(family, tmp_path):
    """The map loads as a nav2 map, has obstacles, keeps the starts' disc free, is accepted."""
    path = maps.make_map(family, 0, 1.0, str(tmp_path), BASE, [0])
    grid = OccupancyMap.load(path)
    assert grid.obstacle.any()
    assert grid.clearance(np.zeros((1, 2)))[0] >= maps.START_FREE - grid.resolution
    assert maps.accepted(params.validate({'map': path}, BASE), [0])


def test_a_map_that_walls_the_starts_in_is_refused(tmp_path):
    """A closed square wall round the start disc: no goal is reachable, so no such map is kept."""
    x, y = maps.grid()
    closed = np.zeros(x.shape, dtype=bool)
    corners = [(-4.5, -4.5), (4.5, -4.5), (4.5, 4.5), (-4.5, 4.5)]
    for k in range(4):
        closed |= maps.segment(x, y, corners[k], corners[(k + 1) % 4], 0.1)
    path = str(tmp_path / 'closed.yaml')
    maps.write(path, closed)
    assert not maps.accepted(params.validate({'map': path}, BASE), [0])
    goals = formations.make(BASE)
    assert OccupancyMap.load(path).clearance(goals[:, :2]).min() > 2.0     # the goals are free


def test_a_robot_boxed_in_at_a_doorway_post_plans_anew_from_where_it_stands(tmp_path):
    """
    Doorways map 100 (a map the law is tuned on), seed 1: a robot strays to 0.4 m of a post.

    There its stretch's pull and the obstacle barrier balance (V = 0), and neither yield arc
    keeps a_o: it stood there to the end of the run. Boxed in, it stages anew from where it
    stands (a new plan, which never comes closer to the post) and the team converges.
    """
    path = maps.make_map('doorways', 100, 1.0, str(tmp_path), BASE, [0, 1])
    sim = Simulation(params.validate({'map': path, 'seed': 1, 'duration': 40.0}, BASE))
    for k in range(sim.steps + 1):
        sim.step(k)
    assert any(old == new == 'STAGE' for _, _, old, new in sim.loop.law.events)
    summary = sim.summary()
    assert summary['converged'] and summary['obstacle_contacts'] == 0, summary
