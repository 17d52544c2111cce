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

"""Robot bodies (core.footprint): nav2's footprint string, and gaps against shapely."""
import math

from formation_control.core.footprint import Body, parse, polygon_gaps, to_string
from formation_control.core.params import ConfigError
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest
from shapely import affinity, geometry

RACECAR = '[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]'
L_SHAPE = '[[0, 0], [1.0, 0], [1.0, 0.3], [0.3, 0.3], [0.3, 1.0], [0, 1.0]]'   # not convex


def shapely_body(polygon, pose):
    shape = geometry.Polygon(polygon)
    shape = affinity.rotate(shape, pose[2], origin=(0.0, 0.0), use_radians=True)
    return affinity.translate(shape, pose[0], pose[1])


def test_nav2s_string_parses_to_its_points_and_back():
    polygon = parse(RACECAR)
    np.testing.assert_array_equal(polygon, [[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15],
                                            [-0.05, 0.15]])
    np.testing.assert_array_equal(parse(to_string(polygon)), polygon)
    assert parse('') is None and parse(' [] ') is None
    parsed = parse('[[1e-1,2],[ -3 , .5 ],[4,-4.0E0]]')
    assert parsed.tolist() == [[0.1, 2], [-3, 0.5], [4, -4]]


@pytest.mark.parametrize('text', [
    '[[0.4, 0.1], [0.4, -0.1]]',                       # two points
    '[[0.4, 0.1], [0.4, -0.1], [-0.1]]',               # a point with one number
    '[0.4, 0.1, 0.4, -0.1, -0.1, 0.0]',                # flat
    '[[0.4, 0.1], [0.4, -0.1], [-0.1, 0.0]',           # unclosed
    '[[0.4, 0.1], [0.4, x], [-0.1, 0.0]]',             # not a number
    '[[0, 0], [1, 1], [1, 0], [0, 1]]',                # a bow tie: edges cross
    '[[0, 0], [1, 0], [1, 0], [0, 1]]',                # a repeated point
])
def test_a_bad_footprint_is_refused_naming_the_parameter(text):
    with pytest.raises(ConfigError, match=r"parameter 'footprint' = .* is invalid: allowed "
                                          r'nav2\'s form "\[\[x0, y0\]'):
        parse(text)


def test_a_footprint_and_a_radius_together_are_refused():
    with pytest.raises(ConfigError, match="'footprint' and 'robot_radius' are both set"):
        Body.of(RACECAR, 0.3)


def test_the_racecar_ahead_of_itself_and_side_by_side():
    body = Body.of(RACECAR)
    me = [[0.0, 0.0, 0.0]] * 3
    others = [[1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.3, 0.0, math.pi]]
    np.testing.assert_allclose(body.gaps(me, others), [1.0 - 0.46, 0.5 - 0.30, 0.0])
    assert body.reach == pytest.approx(math.hypot(0.41, 0.15))


def test_a_disc_and_a_point():
    disc, point = Body(radius=0.3), Body()
    assert point.is_point and not disc.is_point
    np.testing.assert_allclose(disc.gaps([[0, 0, 0], [0, 0, 0]], [[1, 0, 2], [0.5, 0, 0]]),
                               [0.4, 0.0])
    np.testing.assert_allclose(point.gaps([[0, 0, 0]], [[3, 4, 1]]), [5.0])


# a second body's position relative to the first at the origin, and both headings
OTHER_POSE = (st.lists(st.floats(-1.5, 1.5), min_size=2, max_size=2),
              st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi))


@settings(max_examples=200, deadline=None)
@given(st.sampled_from([RACECAR, L_SHAPE]), *OTHER_POSE)
def test_the_gap_is_shapelys_distance(text, xy, th_a, th_b):
    """Any two poses, convex or not: the gap equals shapely's distance (0 on overlap)."""
    polygon = parse(text)
    body = Body(polygon)
    a, b = [0.0, 0.0, th_a], [xy[0], xy[1], th_b]
    want = shapely_body(polygon, a).distance(shapely_body(polygon, b))
    assert body.gaps([a], [b])[0] == pytest.approx(want, abs=1e-12)


def test_one_body_inside_another_is_a_gap_of_zero():
    big = np.array([[[-2, -2], [2, -2], [2, 2], [-2, 2]]], dtype=float)
    small = np.array([[[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]], dtype=float)
    assert polygon_gaps(big, small)[0] == 0.0 and polygon_gaps(small, big)[0] == 0.0


@settings(max_examples=200, deadline=None)
@given(st.sampled_from([RACECAR, L_SHAPE, '[[0.3, 0.2], [0.3, -0.1], [-0.3, -0.15], [-0.3, 0]]']),
       *OTHER_POSE)
def test_the_cover_holds_the_body_and_its_gap_never_exceeds_the_bodies(text, xy, th_a, th_b):
    """(M20): shapely's body lies in the disc; the covers' gap <= the bodies' (shapely's)."""
    polygon = parse(text)
    body = Body(polygon)
    a, b = [0.0, 0.0, th_a], [xy[0], xy[1], th_b]
    corners = np.array(shapely_body(polygon, a).exterior.coords)     # the farthest points
    assert np.hypot(*(corners - body.centres(np.array(a))).T).max() <= body.radius_cover + 1e-12
    centres = body.centres(np.array([a, b]))
    cover_gap = np.hypot(*(centres[0] - centres[1])) - 2.0 * body.radius_cover
    assert cover_gap <= shapely_body(polygon, a).distance(shapely_body(polygon, b)) + 1e-12


def test_the_racecars_cover_is_its_circumscribed_disc():
    body = Body(parse(RACECAR))
    np.testing.assert_allclose(body.centre, [0.18, 0.0])
    assert body.radius_cover == pytest.approx(math.hypot(0.23, 0.15))
    assert body.radius_cover < body.reach               # tighter than the disc about the axle


@pytest.mark.parametrize('text', [RACECAR, L_SHAPE, '[[0.2, 1.2], [0.4, 1.2], [0.4, 1.6]]'])
def test_the_centre_moves_within_lambda_and_alpha_of_the_car(text):
    """(M21) against brute force over curvatures |k| <= kappa: dC/dt = V R(th) (1 - k cy, k cx)."""
    body = Body(parse(text))
    kappa = math.tan(0.8) / 0.325
    lam, alpha = body.centre_motion(kappa)
    k = np.linspace(-kappa, kappa, 20001)
    cx, cy = body.centre
    velocity = np.column_stack([1.0 - k * cy, k * cx])      # per unit speed, in the car's frame
    speed = np.hypot(*velocity.T)
    off = np.abs(np.arctan2(velocity[:, 1], velocity[:, 0]))
    assert speed.max() == pytest.approx(lam, rel=1e-9)
    if alpha < math.pi:
        assert off.max() == pytest.approx(alpha, rel=1e-6)
    else:
        assert off.max() > math.pi / 2                 # it may point backwards: no cone
    assert Body().centre_motion(kappa) == (1.0, 0.0)
