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

"""Car paths round a map's obstacles (M23), against shapely's distances and Reeds-Shepp."""
from formation_control.core import car_path, reeds_shepp
from formation_control.core.footprint import Body
from formation_control.core.occupancy_map import OccupancyMap
import numpy as np
import pytest
from shapely.geometry import box, MultiPoint
from shapely.ops import unary_union

RES = 0.05
RADIUS = 2.45                                   # the reference car's planning radius


def room(walls, size=(16.0, 12.0)):
    """Return a map from (0, 0) of ``size`` [m] at RES and its walls as shapely boxes."""
    w, h = (int(round(v / RES)) for v in size)
    x = (np.arange(w) + 0.5) * RES
    y = (h - 1 - np.arange(h) + 0.5) * RES            # rows from the top
    gx, gy = np.meshgrid(x, y)
    occupied = np.zeros(gx.shape, dtype=bool)
    for x0, y0, x1, y1 in walls:
        occupied |= (gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1)
    rows, cols = np.nonzero(occupied)                   # the occupied cells as squares
    cells = unary_union([box(x[c] - RES / 2, y[r] - RES / 2, x[c] + RES / 2, y[r] + RES / 2)
                         for r, c in zip(rows, cols)])
    return OccupancyMap(occupied, RES), cells


def samples(start, path, spacing=0.02):
    """Return poses (K, 3) every ``spacing`` along ``path`` from ``start``, and its end."""
    pose, out = np.asarray(start, dtype=float), []
    for turn, length in path:
        s = np.linspace(0.0, length, max(2, int(abs(length) / spacing) + 1))
        out.append(reeds_shepp.drive(pose, turn / RADIUS, s))
        pose = out[-1][-1]
    return np.vstack(out), pose


def planner(obstacles, body=Body(), least=0.5, prefer=1.0):
    return car_path.CarPlanner(obstacles, body, RADIUS, least, prefer)


def planned_clear(obstacles, cells, start, goal):
    """
    Return the plan from ``start`` to ``goal`` and its sampled poses, checked.

    It exists, ends on the goal pose and keeps 0.5 m from the walls' cells by shapely's
    exact distance (not the map's distance field).
    """
    path = planner(obstacles).plan(start, goal)
    assert path is not None
    poses, end = samples(start, path)
    assert np.allclose(end, goal, atol=1e-9)
    assert cells.distance(MultiPoint(poses[:, :2])) >= 0.5 - RES
    return path, poses


def test_where_the_shortest_car_path_keeps_the_clearance_it_is_the_plan():
    obstacles, _ = room([(0.0, 11.0, 16.0, 12.0)])            # a wall far off
    start, goal = (3.0, 3.0, 0.3), (9.0, 5.0, -2.0)
    assert planner(obstacles).plan(start, goal) == reeds_shepp.shortest_path(start, goal,
                                                                             RADIUS)


def test_a_path_round_a_wall_keeps_its_clearance_and_ends_on_the_goal_pose():
    """A 6 m wall between start and goal: the shortest car path runs through it."""
    obstacles, cells = room([(5.0, 2.0, 5.2, 8.0)])
    start, goal = (2.0, 5.0, 0.0), (9.0, 5.0, 0.0)
    path, _ = planned_clear(obstacles, cells, start, goal)
    rs = reeds_shepp.shortest_length(start, goal, RADIUS)[0]
    length = sum(abs(v) for _, v in path)
    assert rs < length < 1.6 * (2.0 * np.hypot(3.5, 3.0 + 0.5))   # round one end of it


def test_a_path_through_a_doorway_keeps_off_its_posts():
    """A wall across the room with a 2.2 m doorway away from the straight line."""
    obstacles, cells = room([(7.0, 0.0, 7.2, 7.4), (7.0, 9.6, 7.2, 12.0)])
    _, poses = planned_clear(obstacles, cells, (2.0, 3.0, 0.0), (12.0, 3.0, 0.0))
    assert np.any((np.abs(poses[:, 0] - 7.1) < 0.2) & (poses[:, 1] > 7.4))    # the door


def test_a_body_keeps_its_cover_off_the_walls():
    """A 1 m x 0.6 m box body: its cover disc, not its axle, keeps the clearance."""
    body = Body(np.array([[-0.2, -0.3], [0.8, -0.3], [0.8, 0.3], [-0.2, 0.3]]))
    obstacles, cells = room([(7.0, 0.0, 7.2, 7.4), (7.0, 9.6, 7.2, 12.0)])
    start, goal = (2.0, 3.0, 0.0), (12.0, 3.0, 0.0)
    path = planner(obstacles, body, least=0.3, prefer=0.6).plan(start, goal)
    assert path is not None
    poses, _ = samples(start, path)
    centres = body.centres(poses)
    assert cells.distance(MultiPoint(centres)) >= body.radius_cover + 0.3 - RES


def test_a_start_pressed_to_a_wall_never_drives_closer_to_it():
    obstacles, cells = room([(5.0, 2.0, 5.2, 8.0)])
    start, goal = (4.6, 5.0, 0.0), (2.0, 9.5, np.pi)           # 0.4 m off, facing the wall
    path = planner(obstacles).plan(start, goal)
    assert path is not None
    poses, _ = samples(start, path, spacing=RES / 2)
    start_gap = cells.distance(MultiPoint([start[:2]]))
    assert cells.distance(MultiPoint(poses[:, :2])) >= start_gap - RES


def test_a_goal_walled_in_has_no_path():
    obstacles, _ = room([(8.0, 3.0, 12.0, 3.2), (8.0, 8.8, 12.0, 9.0),
                         (8.0, 3.0, 8.2, 9.0), (11.8, 3.0, 12.0, 9.0)])
    assert planner(obstacles).plan((2.0, 6.0, 0.0), (10.0, 6.0, 0.0)) is None


@pytest.mark.parametrize('path, merged', [
    ([(1, 1.0), (1, 1.0), (0, -1.0)], [(1, 2.0), (0, -1.0)]),
    ([(0, 1.0), (0, -1.0), (0, -1.0)], [(0, 1.0), (0, -2.0)]),
])
def test_pieces_of_one_turn_and_direction_are_merged(path, merged):
    assert car_path._joined(path) == merged


def test_a_start_that_keeps_the_clearance_in_a_heuristic_cell_that_does_not_has_a_path():
    """0.515 m from the wall: its nearest 0.5 m cell's middle lies 0.45 m from it."""
    obstacles, cells = room([(5.0, 2.0, 5.2, 8.0)])
    start, goal = (4.46, 5.025, np.pi), (2.0, 9.5, np.pi)
    assert planner(obstacles).clearance(start) >= 0.5
    planned_clear(obstacles, cells, start, goal)


def test_the_heuristic_found_out_to_a_reach_gives_the_whole_grids_lengths_everywhere():
    """Lengths beyond the reach (or none, in a closed room) are looked up as the whole grid's."""
    obstacles, _ = room([(5.0, 0.0, 5.2, 9.0), (9.0, 3.0, 9.2, 12.0),
                         (12.0, 5.0, 16.0, 5.2), (12.0, 5.0, 12.2, 12.0)])   # and a closed room
    router = planner(obstacles).router
    goal = np.array([2.0, 2.0, 0.0])
    whole = car_path._RouteField(router, 0.5, goal, np.inf)
    rng = np.random.default_rng(0)
    poses = np.column_stack([rng.uniform(-1.0, 17.0, (400, 2)), np.zeros(400)])
    expected = whole.lengths(poses)
    assert np.isfinite(expected).any() and np.isinf(expected).any()
    for reach in (3.0, 12.0, 40.0):
        near = car_path._RouteField(router, 0.5, goal, reach)
        assert near.lengths(np.empty((0, 3))).shape == (0,)     # a pose with no pieces out
        for pose, length in zip(poses, expected):
            assert near.lengths([pose])[0] == length
