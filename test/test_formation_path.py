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

"""A moving formation's reference (M24): the smoothed path and its slots, by brute force."""
import math

from formation_control.core import formation_path as fp
from formation_control.core import formations, reeds_shepp
from formation_control.core.params import ConfigError
from formation_control.core.potentials import wrap_angle
import numpy as np
import pytest
from shapely.geometry import LineString, Point

WAYPOINTS = [0.0, 0.0, 30.0, 0.0, 30.0, 30.0, 10.0, 40.0]
TURNING_RADIUS = 1.0 / math.tan(0.55)                 # the reference car's


def sampled(path, step=0.01):
    """Return the centre's poses (K, 3) every ``step`` m along ``path``, by its clock."""
    times = np.linspace(0.0, path.length, int(round(path.length / step)) + 1) / path.speed
    return np.array([path.centre(t)[0] for t in times])


def test_the_smoothed_path_is_g1_from_first_to_last_waypoint_and_bounded_in_curvature():
    path = fp.FormationPath.of(WAYPOINTS, 1.0)
    poses = sampled(path)
    points = np.reshape(WAYPOINTS, (-1, 2))
    assert np.allclose(poses[0, :2], points[0]) and np.allclose(poses[-1, :2], points[-1])
    steps = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    assert steps.max() < 0.0101                        # no jump in position
    turn = np.abs(wrap_angle(np.diff(poses[:, 2])))
    k_max = np.abs(path.pieces[:, 3]).max()
    # the brute-force curvature (heading change per metre) never exceeds the fillets' own
    assert np.max(turn / steps) <= k_max * (1.0 + 1e-6)
    # the heading is the direction of travel (G1): the chord's direction matches it
    chord = np.arctan2(*np.diff(poses[:, :2], axis=0).T[::-1])
    assert np.abs(wrap_angle(chord - poses[:-1, 2])).max() < 0.01 * k_max


def test_each_fillet_is_tangent_to_both_segments_at_half_the_shorter_one():
    """Corner k's arc comes within rho_k (1 / cos(delta_k / 2) - 1) of it (closed form)."""
    path = fp.FormationPath.of(WAYPOINTS, 1.0)
    points = np.reshape(WAYPOINTS, (-1, 2))
    curve = LineString(sampled(path, 0.005)[:, :2])
    polyline = LineString(points)
    lengths = np.hypot(*np.diff(points, axis=0).T)
    headings = np.arctan2(*np.diff(points, axis=0).T[::-1])
    cuts = []
    for k in range(1, len(points) - 1):
        delta = abs(wrap_angle(headings[k] - headings[k - 1]))
        rho = min(lengths[k - 1], lengths[k]) / 2 / math.tan(delta / 2)
        cuts.append(rho * (1 / math.cos(delta / 2) - 1))
        assert curve.distance(Point(points[k])) == pytest.approx(cuts[-1], abs=2e-4)
    # nowhere farther from the waypoints' polyline than at the deepest corner cut
    assert curve.hausdorff_distance(polyline) == pytest.approx(max(cuts), abs=2e-4)


def test_slots_move_with_their_speeds_and_turn_rates():
    """Finite differences of the slots' poses against their speeds and turn rates."""
    path = fp.FormationPath.of(WAYPOINTS, 0.8)
    offsets = formations.polygon(8, 5.0)[:, :2]
    h = 1e-4
    for t in np.linspace(0.5, path.length / path.speed - 0.5, 37):
        poses, speeds, rates = path.slots(t, offsets)
        before, after = path.slots(t - h, offsets)[0], path.slots(t + h, offsets)[0]
        velocity = (after[:, :2] - before[:, :2]) / (2 * h)
        # each slot's arc length s + a on one piece at t - h and t + h: not at a join
        at = path.arc_length(t)[0] + offsets[:, 0]
        smooth = np.abs(at[:, None] - path.ends[None, :]).min(axis=1) > 2 * h * path.speed
        assert np.allclose(velocity[smooth], (speeds[:, None] * np.column_stack(
            [np.cos(poses[:, 2]), np.sin(poses[:, 2])]))[smooth], atol=1e-5)
        assert np.allclose((wrap_angle(after[:, 2] - before[:, 2]) / (2 * h))[smooth],
                           rates[smooth], atol=1e-6)


def test_each_slot_sits_its_offset_along_and_across_the_path():
    """Against shapely: slot i projects onto the path at s + a_i, |b_i| from it."""
    path = fp.FormationPath.of(WAYPOINTS, 0.8, start=2.0)
    offsets = formations.polygon(8, 5.0)[:, :2]
    ahead = np.abs(offsets[:, 0]).max() + 1.0        # the path continued straight both ways
    first, last = path.at([-ahead, path.length + ahead])[0]
    curve = LineString([first[:2], *sampled(path, 0.002)[:, :2], last[:2]])
    for t in np.linspace(2.0, 2.0 + path.length / path.speed - 0.1, 23):
        s = path.arc_length(t)[0]
        for (x, y, _), (a, b) in zip(path.slots(t, offsets)[0], offsets):
            point = Point(x, y)
            assert curve.distance(point) == pytest.approx(abs(b), abs=1e-3)
            assert curve.project(point) - ahead == pytest.approx(s + a, abs=1e-3)
    # on a straight part the shape is the rigid one
    poses = path.slots(2.0 + 1.0 / path.speed, offsets)[0]
    assert np.allclose(poses[:, :2], offsets + [1.0, 0.0], atol=1e-9)


def test_at_the_end_the_slots_stand_still_on_the_shape_turned_to_the_last_heading():
    path = fp.FormationPath.of(WAYPOINTS, 1.0)
    offsets = formations.line(4, 3.0)[:, :2]
    poses, speeds, rates = path.slots(1e6, offsets)
    last = math.atan2(40.0 - 30.0, 10.0 - 30.0)
    along = np.array([math.cos(last), math.sin(last)])
    assert np.allclose(poses[:, :2], [10.0, 40.0] + offsets[:, :1] * along, atol=1e-9)
    assert np.allclose(poses[:, 2], last) and not speeds.any() and not rates.any()
    assert np.allclose(path.end_slots(offsets), poses)


def test_the_offsets_of_the_last_slots_are_the_shape():
    """An agent takes its offset from its goal, the slot where the path ends."""
    path = fp.FormationPath.of(WAYPOINTS, 1.0)
    offsets = formations.polygon(8, 5.0)[:, :2]
    assert np.allclose(path.offsets_of(path.end_slots(offsets)), offsets, atol=1e-12)


@pytest.mark.parametrize('flat, needle', [
    ([0.0, 0.0, 1.0], "'formation_path' = [0.0, 0.0, 1.0] is invalid: allowed an even number"),
    ([0.0, 0.0, 5.0, 0.0, 5.0, 0.0], 'waypoints 1 and 2 are the same point (5, 0)'),
    ([0.0, 0.0, 5.0, 0.0, 0.0, 0.0], 'it turns back at waypoint 1 (5, 0)'),
])
def test_a_path_that_is_no_path_is_refused_naming_the_parameter(flat, needle):
    with pytest.raises(ConfigError) as error:
        fp.FormationPath.of(flat, 1.0)
    assert needle in str(error.value)


def refusal(path, offsets):
    """Return the line ``check`` refuses ``path`` with (the reference car, gain_c 2)."""
    with pytest.raises(ConfigError) as error:
        fp.check(path, offsets, TURNING_RADIUS, 2.0)
    return str(error.value)


def test_a_turn_too_tight_for_a_slot_is_refused_with_the_radius_that_works():
    offsets = formations.polygon(8, 5.0)[:, :2]
    tight = fp.FormationPath.of([0.0, 0.0, 6.0, 0.0, 6.0, 6.0], 0.5)      # radius 3 m
    line = refusal(tight, offsets)
    assert "'formation_path' is invalid: its turn from (3.00, 0.00) has radius 3.00 m" in line
    needed = float(line.split('allowed turns of radius >= ')[1].split(' m')[0])
    # the radius it names works: a corner of that radius (rounded up) is accepted
    half = math.ceil(needed * 100) / 100
    fp.check(fp.FormationPath.of([0.0, 0.0, 2 * half, 0.0, 2 * half, 2 * half], 0.5), offsets,
             TURNING_RADIUS, 2.0)
    refusal(fp.FormationPath.of([0.0, 0.0, 2 * half - 0.05, 0.0, 2 * half - 0.05, 2 * half],
                                0.5), offsets)


def test_a_speed_too_fast_for_the_outer_slots_on_the_turns_is_refused_with_the_speed_that_works():
    offsets = formations.polygon(8, 5.0)[:, :2]
    line = refusal(fp.FormationPath.of([0.0, 0.0, 30.0, 0.0, 30.0, 30.0], 1.5), offsets)
    assert "'formation_speed' = 1.5 is invalid" in line and 'past 0.8 gain_c = 1.60' in line
    fastest = float(line.split('allowed <= ')[1])
    assert fastest == pytest.approx(1.6 / (1 + 5 / 15), abs=0.01)       # the outer slot
    fp.check(fp.FormationPath.of([0.0, 0.0, 30.0, 0.0, 30.0, 30.0], fastest), offsets,
             TURNING_RADIUS, 2.0)


def test_a_slot_turns_on_the_parallel_curve_whatever_its_place_along():
    """Slots (a, +-1) circle at rho - 1 on the turn of radius rho they are inside, any a."""
    least = reeds_shepp.PLAN_FACTOR * TURNING_RADIUS
    for side in (1.0, -1.0):                                  # a left turn, a right turn
        tight = fp.FormationPath.of([0.0, 0.0, 2.0, 0.0, 2.0, 2.0 * side], 0.5)   # 1 m
        for ahead in (-3.0, 0.0, 3.0):
            offsets = np.array([[ahead, side], [ahead, -2.0 * side]])
            line = refusal(tight, offsets)
            needed = float(line.split('allowed turns of radius >= ')[1].split(' m')[0])
            assert needed == pytest.approx(least + 1.0, abs=0.005)


def test_slots_that_come_too_close_on_a_turn_are_refused_naming_them():
    """(0, 0) and (1, 1.2) are 1.56 m apart; on a left turn of radius 3.65 m, 1.45 m."""
    offsets = np.array([[0.0, 0.0], [1.0, 1.2]])
    spacing = (1.5, 'the barrier reach bump_b of the pose law')
    corner = 3.65 * math.tan(math.pi / 4)                 # a right-angle fillet of 3.65 m
    turn = fp.FormationPath.of([0.0, 0.0, 2 * corner, 0.0, 2 * corner, 2 * corner], 0.5)
    with pytest.raises(ConfigError) as error:
        fp.check(turn, offsets, TURNING_RADIUS, 2.0, spacing)
    line = str(error.value)
    assert "'formation_path' is invalid: slots 0 and 1 come 1.45" in line
    assert 'closer than 1.5 m (the barrier reach bump_b of the pose law)' in line
    wide = fp.FormationPath.of([0.0, 0.0, 20.0, 0.0, 20.0, 20.0], 0.5)
    fp.check(wide, offsets, TURNING_RADIUS, 2.0, spacing)
