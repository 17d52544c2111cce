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
