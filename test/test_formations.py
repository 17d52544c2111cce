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

"""Formations and parameters."""
from formation_control.core import formations, params
import numpy as np
import pytest


def test_polygon_is_the_papers_octagon():
    g = formations.polygon(8, 10.0)
    np.testing.assert_allclose(g[0], [0.0, 10.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(g[2], [10.0, 0.0, np.pi / 2], atol=1e-12)
    np.testing.assert_allclose(g[4, 2], np.pi)                 # 2 pi i / N wrapped to (-pi, pi]
    np.testing.assert_allclose(g[6, 2], -np.pi / 2)
    np.testing.assert_allclose(np.hypot(g[:, 0], g[:, 1]), 10.0)


def test_line_and_grid_spacing():
    ln = formations.line(4, 2.0)
    np.testing.assert_allclose(ln[:, 0], [-3, -1, 1, 3])
    gr = formations.grid(5, 3.0)
    d = np.linalg.norm(gr[:, None, :2] - gr[None, :, :2], axis=-1) + np.eye(5) * 99
    assert d.min() == pytest.approx(3.0)
    assert len({tuple(p) for p in gr[:, :2]}) == 5


def test_pose_list_from_yaml_and_too_few_poses():
    cfg = params.validate({'num_robots': 2, 'formation': 'poses',
                           'formation_poses': [0, 0, 0, 1, 2, 7.0]})
    g = formations.make(cfg)
    np.testing.assert_allclose(g[1], [1, 2, 7.0 - 2 * np.pi])
    with pytest.raises(params.ConfigError, match='formation_poses'):
        params.validate({'num_robots': 3, 'formation': 'poses', 'formation_poses': [0, 0, 0]})


@pytest.mark.parametrize('name, value, needle', [
    ('sensing_radius', 0.0, '> 0.0'), ('bump_p', 1, '>= 2'), ('rate_hz', -1.0, '> 0.0'),
    ('controller', 'magic', 'one of paper, chained, pose'), ('num_robots', 2.5, 'an integer'),
    ('gain_c', float('nan'), 'a number'), ('integration_step', 0.05, '<= 0.01'),
])
def test_bad_parameters_name_the_value_and_range(name, value, needle):
    with pytest.raises(params.ConfigError) as exc:
        params.validate({name: value})
    assert f"'{name}'" in str(exc.value) and needle in str(exc.value)


def test_cross_rules_and_unknown_names():
    with pytest.raises(params.ConfigError, match='bump_a'):
        params.validate({'bump_a': 1.5, 'bump_b': 1.5})
    with pytest.raises(params.ConfigError, match="unknown parameter 'gain'"):
        params.validate({'gain': 1})


@pytest.mark.parametrize('over, name, smallest', [
    ({'num_robots': 64}, 'formation_radius', 15.286),            # 0.981 m apart on 10 m
    ({'num_robots': 8, 'formation_radius': 1.5}, 'formation_radius', 1.960),
    ({'formation': 'line', 'formation_spacing': 1.2}, 'formation_spacing', 1.5),
    ({'formation': 'grid', 'num_robots': 9, 'formation_spacing': 1.0}, 'formation_spacing', 1.5),
])
def test_a_formation_the_pose_law_cannot_rest_in_is_refused_with_the_smallest_value(
        over, name, smallest):
    """Goals closer than bump_b: one line naming the parameter and the value that works."""
    cfg = params.validate(over)
    with pytest.raises(params.ConfigError) as exc:
        formations.make(cfg)
    message = str(exc.value)
    assert f"parameter '{name}'" in message and f'allowed >= {smallest:g}' in message
    fixed = formations.make(params.validate({name: smallest}, cfg))   # the value works
    d = np.linalg.norm(fixed[:, None, :2] - fixed[None, :, :2], axis=-1) + 9 * np.eye(len(fixed))
    assert d.min() >= cfg.bump_b
    with pytest.raises(params.ConfigError):
        formations.make(params.validate({name: smallest - 0.002}, cfg))


def test_goal_poses_too_close_are_refused_naming_the_pair():
    flat = [0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 5.0, 1.0, 0.0]
    cfg = params.validate({'num_robots': 3, 'formation': 'poses', 'formation_poses': flat})
    with pytest.raises(params.ConfigError, match=r"'formation_poses'.*goals 1 and 2 are 1.000"):
        formations.make(cfg)
    paper = params.validate({'controller': 'paper'}, cfg)      # s_f: zero potential at 1 m
    assert formations.make(paper).shape == (3, 3)


def test_starts_closer_than_the_collision_distance_are_refused():
    from formation_control.core import scenario
    cfg = params.validate({'num_robots': 2, 'initial_poses': [0.0, 0.0, 0.0, 0.0, 0.05, 1.0]})
    with pytest.raises(params.ConfigError, match=r"'initial_poses'.*robots 0 and 1 start 0.050"):
        scenario.from_config(cfg)
    with pytest.raises(params.ConfigError, match="'init_min_separation' = 0.05"):
        scenario.from_config(params.validate({'init_min_separation': 0.05}))


RACECAR = {'footprint': '[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]',
           'sensing_radius': 3.0}


@pytest.mark.parametrize('over, name, smallest', [
    ({'num_robots': 20, 'formation_radius': 5.0, **RACECAR}, 'formation_radius', 7.701),
    ({'formation': 'line', 'formation_spacing': 2.0, **RACECAR}, 'formation_spacing', 2.41),
])
def test_with_a_body_the_goals_leave_the_barrier_room_between_the_covers(over, name, smallest):
    """The pose law rests at goals whose bodies' covers are bump_b apart (M22), any headings."""
    cfg = params.validate(over)
    with pytest.raises(params.ConfigError) as exc:
        formations.make(cfg)
    assert f"parameter '{name}'" in str(exc.value) and f'allowed >= {smallest:g}' in str(exc.value)
    fixed = formations.make(params.validate({name: smallest}, cfg))
    body = cfg.body
    for turn in np.linspace(-np.pi, np.pi, 13):                 # any headings at the goals
        poses = fixed + [0.0, 0.0, turn]
        centres = body.centres(poses)
        i, j = np.triu_indices(len(poses), 1)
        covers = np.hypot(*(centres[i] - centres[j]).T) - 2.0 * body.radius_cover
        assert covers.min() >= cfg.bump_b - 1e-9
