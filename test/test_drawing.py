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

"""The bodies as the figures and RViz draw them."""
from builtin_interfaces.msg import Time
from formation_control.core.footprint import Body, parse
from formation_control.ros.supervisor.markers import path_markers, team_markers
from formation_control.sim import figures
import matplotlib.pyplot as plt
import numpy as np
import pytest
from shapely import affinity, geometry

RACECAR = '[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]'
POSES = np.array([[0.0, 0.0, 0.3], [1.0, 2.0, -2.0], [0.4, 0.1, 1.0]])


def shapely_outline(pose):
    shape = affinity.rotate(geometry.Polygon(parse(RACECAR)), pose[2], origin=(0, 0),
                            use_radians=True)
    return affinity.translate(shape, pose[0], pose[1])


def test_rviz_draws_each_known_robots_body_as_its_footprint():
    poses = [tuple(POSES[0]), None, tuple(POSES[2])]
    out = team_markers(poses, POSES, 2.0, Time(), Body(parse(RACECAR)))
    bodies = [m for m in out.markers if m.ns == 'bodies']
    assert [m.id for m in bodies] == [0, 2]
    for marker, pose in zip(bodies, POSES[[0, 2]]):
        drawn = geometry.Polygon([(p.x, p.y) for p in marker.points])
        assert drawn.symmetric_difference(shapely_outline(pose)).area < 1e-12
    point = team_markers(poses, POSES, 2.0, Time(), Body())
    assert not [m for m in point.markers if m.ns == 'bodies']


def test_a_disc_is_drawn_round_its_axle():
    rings = Body(radius=0.3).closed_outlines(POSES)
    np.testing.assert_allclose(np.hypot(*(rings - POSES[:, None, :2]).transpose(2, 0, 1)), 0.3)
    np.testing.assert_array_equal(rings[:, 0], rings[:, -1])


def test_fig3_shows_the_gaps_between_bodies_and_fig2_their_outlines():
    body = Body(parse(RACECAR))
    t = np.array([0.0, 1.0])
    poses = np.stack([POSES, POSES + [0.1, 0.0, 0.0]])
    fig, ax = plt.subplots()
    figures.inter_robot(ax, t, poses, body)
    i, j = np.triu_indices(3, 1)
    segments = ax.collections[0].get_segments()
    plotted = np.array([s[:, 1] for s in segments])
    want = np.array([[shapely_outline(p[a]).distance(shapely_outline(p[b])) for p in poses]
                     for a, b in zip(i, j)])
    np.testing.assert_allclose(plotted, want, atol=1e-12)
    plt.close(fig)
    fig, ax = plt.subplots()
    figures.trajectories(ax, poses, POSES, body=body)
    drawn = [c for c in ax.collections if hasattr(c, 'get_segments')
             and len(c.get_segments()) == 3 and len(c.get_segments()[0]) == 5]
    assert len(drawn) == 2                     # at the goals and at the final poses
    plt.close(fig)


def test_a_moving_formation_draws_its_path_and_where_its_slots_are():
    from formation_control.core.formation_path import FormationPath
    path = FormationPath.of([0.0, 0.0, 20.0, 0.0, 20.0, 20.0], 0.5, start=1.0)
    offsets = np.array([[0.0, 2.0], [0.0, -2.0]])
    centre, slots = path.polyline(0.5), path.slots(11.0, offsets)[0]
    line, *arrows = path_markers(centre, slots, Time())
    assert line.ns == 'path' and line.type == line.LINE_STRIP and line.header.frame_id == 'map'
    assert [(p.x, p.y) for p in line.points] == [tuple(c) for c in centre]
    assert [a.ns for a in arrows] == ['slots', 'slots'] and [a.id for a in arrows] == [0, 1]
    for arrow, (x, y, th) in zip(arrows, slots):
        o = arrow.pose.orientation
        assert (arrow.pose.position.x, arrow.pose.position.y) == (x, y)
        assert 2 * np.arctan2(o.z, o.w) == pytest.approx(th)
