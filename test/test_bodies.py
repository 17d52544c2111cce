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

"""
The measures count bodies, not axles (footprint, robot_radius, collision_distance).

Two racecars abreast with their axles 0.25 m apart overlap (their bodies are 0.30 m
wide): a collision, where the point car's measures saw 0.25 m and none.
"""
import json

from formation_control.core import params, scenario
from formation_control.core.metrics import Metrics
from formation_control.core.params import ConfigError
from formation_control.ros.records.run_records import RunRecords
from formation_control.ros.records.run_summary import from_csvs
import numpy as np
import pytest
from shapely import affinity, geometry

RACECAR = '[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]'
GOALS = np.array([[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [0.0, 5.0, 0.0]])


def shapely_gap(cfg, a, b):
    polygon = cfg.body.polygon

    def at(q):
        shape = affinity.rotate(geometry.Polygon(polygon), q[2], origin=(0, 0),
                                use_radians=True)
        return affinity.translate(shape, q[0], q[1])
    return at(a).distance(at(b))


def racecar(**values):
    return params.validate({'footprint': RACECAR, 'num_robots': 3, **values})


def test_overlapping_bodies_are_a_collision_the_point_car_missed():
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.25, 0.0], [3.0, 3.0, 0.0]])
    cfg = racecar()
    bodies, points = Metrics(GOALS, body=cfg.body), Metrics(GOALS)
    for m in (bodies, points):
        m.observe(0.0, poses)
    assert points.summary()['collisions'] == 0
    assert bodies.summary()['collisions'] == 1 and bodies.collision_pairs[0] == {(0, 1)}
    assert bodies.summary()['min_separation'] == 0.0


def test_the_least_body_gap_over_a_crowd_is_shapelys():
    rng = np.random.default_rng(7)
    cfg = racecar(num_robots=6)
    goals = np.column_stack([np.arange(6.0) * 5, np.zeros(6), np.zeros(6)])
    metrics = Metrics(goals, body=cfg.body, collision_distance=cfg.collision_distance)
    want, hits = np.inf, set()
    for k in range(30):
        poses = np.column_stack([rng.uniform(-1.5, 1.5, (6, 2)), rng.uniform(-3, 3, 6)])
        metrics.observe(0.02 * k, poses)
        for i in range(6):
            for j in range(i + 1, 6):
                gap = shapely_gap(cfg, poses[i], poses[j])
                want = min(want, gap)
                if gap < cfg.collision_distance:
                    hits.add((i, j))
    assert metrics.summary()['min_separation'] == pytest.approx(want, abs=1e-12)
    assert metrics.collision_pairs[0] == hits


def test_the_collision_distance_is_a_parameter():
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.6, 0.0], [3.0, 3.0, 0.0]])   # gap 0.30 m
    for distance, collisions in ((0.25, 0), (0.35, 1)):
        cfg = racecar(collision_distance=distance)
        m = Metrics(GOALS, body=cfg.body, collision_distance=cfg.collision_distance)
        m.observe(0.0, poses)
        assert m.summary()['collisions'] == collisions


def test_a_disc_body_by_robot_radius():
    cfg = params.validate({'robot_radius': 0.3, 'num_robots': 3})
    m = Metrics(GOALS, body=cfg.body)
    m.observe(0.0, np.array([[0.0, 0.0, 0.0], [0.65, 0.0, 1.0], [3.0, 3.0, 0.0]]))
    assert m.summary()['min_separation'] == pytest.approx(0.05)
    assert m.summary()['collisions'] == 1


def test_starts_too_close_for_the_bodies_are_refused_with_the_smallest_value():
    with pytest.raises(ConfigError, match=r"'init_min_separation' = 0.9 is invalid: allowed "
                                          r'>= 0.9732 \(collision_distance \+ 2 x the reach'):
        scenario.from_config(racecar(init_min_separation=0.9, init_radius=2.5))
    assert len(scenario.from_config(racecar(init_min_separation=0.98, init_radius=2.5))) == 3


def test_given_starts_whose_bodies_overlap_are_refused_naming_the_robots():
    starts = [0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 5.0, 5.0, 0.0]     # 0 and 1 nose to tail
    with pytest.raises(ConfigError, match=r'robots 0 and 1 start 0.000 m apart, body to body '
                                          r"\('footprint'\)"):
        scenario.from_config(racecar(initial_poses=starts, init_min_separation=1.0))


def test_distances_csv_holds_the_body_gaps_and_the_rebuilt_summary_counts_them(tmp_path):
    cfg = racecar()
    records = RunRecords(str(tmp_path / 'run'), 3, [], cfg.body)
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.25, 0.0], [3.0, 3.0, 0.0]])
    records.sample(0.0, poses, np.zeros(3), np.zeros(3))
    records.close()
    row = (tmp_path / 'run' / 'distances.csv').read_text().splitlines()[1].split(',')
    assert float(row[1]) == 0.0                              # d_0_1: the bodies overlap
    assert float(row[2]) == pytest.approx(shapely_gap(cfg, poses[0], poses[2]), abs=1e-6)
    summary = from_csvs(str(tmp_path / 'run'), cfg, None)
    assert summary['collisions'] == 1 and json.dumps(summary)


def test_a_bad_footprint_is_one_line_from_formation_sim(tmp_path):
    from formation_control.sim import cli
    code = cli.main(['--config', str(_config(tmp_path, footprint='[[0, 0], [1, 0]]')),
                     '--out', str(tmp_path / 'run')])
    assert code == 2


def _config(tmp_path, **values):
    import yaml
    path = tmp_path / 'params.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
    return path
