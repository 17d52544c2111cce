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

"""Routes round a map's obstacles (M16) and the obstacle barrier (M15), against brute force."""
from formation_control.core import potentials, route
from formation_control.core.occupancy_map import OccupancyMap
import numpy as np

RES = 0.05


def wall_map(size=(200, 160), wall=((3.0, 2.0), (7.0, 2.4))):
    """Return a 10 x 8 m map at RES from (0, 0) with one rectangular wall (x, y corners)."""
    w, h = size
    x = (np.arange(w) + 0.5) * RES
    y = (h - 1 - np.arange(h) + 0.5) * RES            # rows from the top
    gx, gy = np.meshgrid(x, y)
    (x0, y0), (x1, y1) = wall
    return OccupancyMap((gx >= x0) & (gx <= x1) & (gy >= y0) & (gy <= y1), RES)


def brute_clearance(points, m):
    """Distance from each point to the nearest obstacle cell's edge, by brute force."""
    rows, cols = np.nonzero(m.obstacle)
    h = m.obstacle.shape[0]
    centres = np.column_stack([(cols + 0.5) * RES, (h - 1 - rows + 0.5) * RES])
    d = np.hypot(*(points[:, None, :] - centres[None]).transpose(2, 0, 1))
    return d.min(axis=1) - 0.5 * RES


def test_a_route_round_a_wall_keeps_its_clearance_on_every_segment():
    m = wall_map()
    start, end = np.array([5.0, 0.5]), np.array([5.0, 4.5])      # the wall between them
    assert not route.segment_clear(m, start, end, 0.5)
    path = route.Router(m).route(start, end, 1.0)
    assert path is not None and np.allclose(path[-1], end) and len(path) >= 2
    polyline = np.vstack([start, path])
    samples = np.vstack([a + np.linspace(0, 1, 50)[:, None] * (b - a)
                         for a, b in zip(polyline[:-1], polyline[1:])])
    assert brute_clearance(samples, m).min() >= 1.0 - 2 * RES
    length = route.arc_lengths(polyline[None])[0, -1]
    assert length < 1.3 * (2 * np.hypot(2.0 + 1.0, 2.0))        # round one end, not far off


def test_a_straight_line_is_its_own_route_and_an_enclosed_goal_has_none():
    path = route.Router(wall_map()).route([1.0, 1.0], [1.0, 6.0], 0.5)
    assert np.allclose(path, [[1.0, 6.0]])
    walls = np.ones((60, 60), dtype=bool)
    walls[5:55, 5:55] = False                                     # a room with no door
    room = OccupancyMap(np.pad(walls, 20), RES)                   # room from 1.25 to 3.75 m
    inside, outside = [2.5, 2.5], [0.4, 0.4]
    assert route.Router(room).route(inside, outside, 0.3) is None
    assert route.Router(room).route(inside, [2.0, 2.0], 0.3) is not None


def test_the_nearest_free_cell_is_the_first_argmin_over_every_free_cell():
    rng = np.random.default_rng(3)
    x, y = np.meshgrid(np.arange(90) * RES, np.arange(120) * RES)
    pockets = rng.uniform(0.0, 6.0, (5, 2))                  # free discs in a filled map
    m = OccupancyMap(np.all(np.hypot(x[..., None] - pockets[:, 0], y[..., None] - pockets[:, 1])
                            > 0.6, axis=-1), RES, (-1.0, 0.5))
    router = route.Router(m)
    _, free, _ = router.graph(0.1)
    middles = router.centres(free)
    corner = middles[0]
    points = np.vstack([rng.uniform([-3.0, -2.0], [6.0, 9.0], (300, 2)),   # some off the map
                        corner + router.cell * rng.integers(-3, 8, (100, 2)) / 2])   # ties
    for p in points:
        assert router.nearest(p, 0.1) == free[np.argmin(np.sum((middles - p) ** 2, axis=1))]
    filled = np.ones((30, 30), dtype=bool)              # 1 m cells: distances exact
    for i, j in ((7, 12), (16, 15)):                     # both 5 m from cell (12, 12); the
        filled[29 - j, i] = False                        # first in flat order is the answer
    router = route.Router(OccupancyMap(filled, 1.0), 1.0)
    assert router.nearest([12.5, 12.5], 0.4) == 7 * 30 + 12


def test_segments_are_judged_at_every_sample_as_one_at_a_time_and_by_brute_force():
    m = wall_map()
    rng = np.random.default_rng(3)
    starts = rng.uniform([0.0, 0.0], [10.0, 8.0], (300, 2))
    ends = starts + rng.normal(0.0, 3.0, (300, 2))
    ends[:3] = starts[:3]                                         # points, too
    for clearance in (0.2, 0.7):
        clear = route.segments_clear(m, starts, ends, clearance)
        for a, b, ok in zip(starts, ends, clear):
            count = max(2, int(np.ceil(np.hypot(*(b - a)) / (0.5 * RES))) + 1)
            samples = a + np.linspace(0.0, 1.0, count)[:, None] * (b - a)
            assert ok == np.all(m.clearance(samples) >= clearance)
            assert ok == route.segment_clear(m, a, b, clearance)
            # the samples (half a cell apart) miss at most a quarter cell between them
            assert not ok or brute_clearance(samples, m).min() >= clearance - RES
        assert 0.2 < clear.mean() < 0.95                           # both kinds are tried
    assert route.segments_clear(m, starts[0], ends[:0], 0.2).shape == (0,)
    # one end for many starts, as one start for many ends
    np.testing.assert_array_equal(route.segments_clear(m, starts, ends[0], 0.2),
                                  [route.segment_clear(m, a, ends[0], 0.2) for a in starts])


def test_the_clearance_changes_by_at_most_slope_per_metre_as_segments_clear_assumes():
    m = wall_map()
    rng = np.random.default_rng(4)
    p = rng.uniform([-2.0, -2.0], [12.0, 10.0], (20000, 2))     # beyond the map's edges too
    q = p + rng.normal(0.0, 0.1, p.shape)
    change = np.abs(m.clearance(p) - m.clearance(q))
    ratio = change / np.hypot(*(p - q).T)
    assert ratio.max() <= route.SLOPE + 1e-9
    assert ratio.max() > 0.9                       # pairs on the steepest slopes were tried


def test_project_and_point_at_walk_polylines_of_any_length():
    lines = route.pad([np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 3.0]]),
                       np.array([[1.0, 1.0], [1.0, -1.0]])])         # the short one padded
    assert route.arc_lengths(lines).tolist() == [[0.0, 2.0, 5.0], [0.0, 2.0, 2.0]]
    np.testing.assert_allclose(route.project(lines, np.array([[2.5, 1.0], [3.0, 0.5]])),
                               [3.0, 0.5])
    np.testing.assert_allclose(route.project(lines, np.array([[-1.0, 0.2], [1.0, -4.0]])),
                               [0.0, 2.0])
    np.testing.assert_allclose(route.point_at(lines, np.array([3.5, 1.5])),
                               [[2.0, 1.5], [1.0, -0.5]])
    np.testing.assert_allclose(route.point_at(lines, np.array([9.0, 9.0])),
                               [[2.0, 3.0], [1.0, -1.0]])                # clipped to the ends


def test_the_obstacle_barrier_is_m3_on_the_clearance_and_its_force_its_gradient():
    m = wall_map()
    bump = (0.5, 1.0, 2)
    pts = np.array([[5.0, 1.3], [2.6, 2.2], [7.5, 3.1], [5.0, 0.2]])  # within b, and beyond
    d = m.clearance(pts)
    s = 0.5 * d * d
    expected = np.where(d < 1.0, potentials.collision(s, 0.5, 0.5, 1.0, 2), 0.0)
    np.testing.assert_allclose(potentials.obstacle_barrier(pts, m, bump), expected)
    assert potentials.obstacle_barrier(pts, m, bump)[-1] == 0.0 and d[-1] > 1.0
    h = 1e-6
    fd = np.column_stack([
        (potentials.obstacle_barrier(pts + [h, 0], m, bump)
         - potentials.obstacle_barrier(pts - [h, 0], m, bump)) / (2 * h),
        (potentials.obstacle_barrier(pts + [0, h], m, bump)
         - potentials.obstacle_barrier(pts - [0, h], m, bump)) / (2 * h)])
    np.testing.assert_allclose(potentials.obstacle_force(pts, m, bump), fd, rtol=1e-4,
                               atol=1e-6)
    closer = potentials.obstacle_barrier(np.array([[5.0, 1.9], [5.0, 1.99]]), m, bump)
    assert closer[1] > 100 * closer[0] > 0                      # grows without bound at contact


def test_no_map_no_barrier():
    pts = np.zeros((3, 2))
    assert potentials.obstacle_barrier(pts, None, (0.5, 1.0, 2)).tolist() == [0.0] * 3
    assert potentials.obstacle_force(pts, None, (0.5, 1.0, 2)).shape == (3, 2)
