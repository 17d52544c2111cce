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

"""The map as obstacles: nav2's file semantics, the distance field against closed forms."""
from formation_control.core.occupancy_map import occupancy, OccupancyMap
from formation_control.core.params import ConfigError
import numpy as np
from PIL import Image
import pytest
import yaml

RES = 0.05


def disc_map(centre=(2.0, 1.0), radius=0.5, size=(100, 80)):
    """Return a W x H map at RES from origin (0, 0), one round obstacle; rows from the top."""
    w, h = size
    x = (np.arange(w) + 0.5) * RES
    y = (h - 1 - np.arange(h) + 0.5) * RES
    gx, gy = np.meshgrid(x, y)
    return np.hypot(gx - centre[0], gy - centre[1]) <= radius


def test_clearance_of_a_round_obstacle_is_the_distance_to_its_edge():
    m = OccupancyMap(disc_map(), RES)
    rng = np.random.default_rng(0)
    pts = rng.uniform([0.2, 0.2], [4.8, 3.8], (400, 2))
    exact = np.maximum(np.hypot(pts[:, 0] - 2.0, pts[:, 1] - 1.0) - 0.5, 0.0)
    np.testing.assert_allclose(m.clearance(pts), exact, atol=1.5 * RES)
    far = pts[exact > 0.3]
    g = m.gradient(far)
    away = (far - [2.0, 1.0]) / np.hypot(*(far - [2.0, 1.0]).T)[:, None]
    assert np.all(np.sum(g * away, axis=1) > 0.95)              # points straight away


def test_gradient_is_the_clearances_derivative():
    m = OccupancyMap(disc_map(), RES)
    pts = np.array([[3.11, 2.03], [0.73, 0.41], [2.52, 2.66]])
    h = 1e-6
    fd = np.column_stack([(m.clearance(pts + [h, 0]) - m.clearance(pts - [h, 0])) / (2 * h),
                          (m.clearance(pts + [0, h]) - m.clearance(pts - [0, h])) / (2 * h)])
    np.testing.assert_allclose(m.gradient(pts), fd, atol=1e-5)


def test_nav2_pixel_semantics():
    grey = np.array([[0, 255, 128, 10]])
    occ, free = occupancy(grey, False, 0.65, 0.196)
    assert occ.tolist() == [[True, False, False, True]]
    assert free.tolist() == [[False, True, False, False]]       # 128: unknown
    occ, free = occupancy(grey, True, 0.65, 0.196)               # negate: white occupied
    assert occ.tolist() == [[False, True, False, False]]


def write_map(tmp_path, pixels, **over):
    Image.fromarray(pixels).save(tmp_path / 'm.pgm')
    meta = {'image': 'm.pgm', 'resolution': RES, 'origin': [-1.0, -2.0, 0.0],
            'occupied_thresh': 0.65, 'free_thresh': 0.196, 'negate': 0, **over}
    (tmp_path / 'm.yaml').write_text(yaml.safe_dump(meta))
    return tmp_path / 'm.yaml'


def test_a_map_file_round_trip_places_the_obstacle_where_the_image_has_it(tmp_path):
    image = np.full((40, 60), 254, dtype=np.uint8)
    image[5, 50] = 0                                  # row 5 from the top, column 50
    m = OccupancyMap.load(write_map(tmp_path, image))
    cell_centre = np.array([-1.0 + 50.5 * RES, -2.0 + (40 - 5 - 0.5) * RES])
    assert m.clearance(cell_centre[None])[0] == 0.0
    assert abs(m.clearance((cell_centre - [1.0, 0.0])[None])[0] - (1.0 - 0.5 * RES)) < RES
    unknown = image.copy()
    unknown[20, 10] = 128                             # unknown counts as an obstacle
    m = OccupancyMap.load(write_map(tmp_path, unknown))
    assert m.clearance(np.array([[-1.0 + 10.5 * RES, -2.0 + 19.5 * RES]]))[0] == 0.0


@pytest.mark.parametrize('over, needle', [
    ({'resolution': -1}, "'resolution' = -1 is invalid"),
    ({'origin': [0, 0, 0.3]}, 'yaw = 0.3 is invalid'),
    ({'mode': 'scale'}, "'mode' = 'scale' is invalid: allowed trinary"),
    ({'image': 'missing.pgm'}, 'missing.pgm'),
])
def test_bad_map_files_are_one_clear_error(tmp_path, over, needle):
    path = write_map(tmp_path, np.full((4, 4), 254, dtype=np.uint8), **over)
    with pytest.raises(ConfigError, match=needle.replace('(', r'\(')):
        OccupancyMap.load(path)
    (tmp_path / 'bad.yaml').write_text('image: m.pgm\n')
    with pytest.raises(ConfigError, match='missing resolution, origin'):
        OccupancyMap.load(tmp_path / 'bad.yaml')


def test_a_map_without_obstacles():
    m = OccupancyMap(np.zeros((5, 5), dtype=bool), RES)
    assert np.isinf(m.clearance(np.zeros((2, 2)))).all()
    assert (m.gradient(np.zeros((2, 2))) == 0.0).all()


def test_the_shipped_pillars_map():
    m = OccupancyMap.load('config/maps/pillars.yaml')
    centres = 5 * np.array([[np.cos(np.radians(a)), np.sin(np.radians(a))]
                            for a in (45, 135, 225, 315)])
    assert (m.clearance(centres) == 0.0).all()
    beside = centres * (1 + 0.8 / 5)                          # 0.8 m out: 0.3 m from the edge
    np.testing.assert_allclose(m.clearance(beside), 0.3, atol=RES)
    route = np.column_stack([np.zeros(201), np.linspace(0.0, 10.0, 201)])   # robot 0's
    blocked = route[m.clearance(route) == 0.0]
    assert len(blocked) and np.abs(blocked[:, 1] - 6.0).max() <= 0.15
    assert m.clearance(np.array([[0.0, 0.0]]))[0] > 4.0        # the start disc is clear
