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

"""The simulator and `formation-sim`: outputs, determinism, batch, and bad input."""
import csv
import json
import pathlib
import subprocess

import executables
from formation_control.core import params
from formation_control.sim import cli, simulator
from formation_control.sim.recording import read_trajectory, TRAJECTORY_COLUMNS, TrajectoryWriter
import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def sim(*args, cwd=None):
    return subprocess.run([executables.command('formation-sim'), *args], capture_output=True,
                          text=True, timeout=300, cwd=cwd)


@pytest.fixture(scope='module')
def pose_run(tmp_path_factory):
    out = tmp_path_factory.mktemp('pose')
    r = sim('--controller', 'pose', '--seed', '2', '--duration', '40', '--out', str(out))
    assert r.returncode == 0, r.stderr
    return out, r


def test_run_writes_trajectory_summary_and_figures(pose_run):
    out, r = pose_run
    summary = json.loads((out / 'summary.json').read_text())
    for key in ('converged', 't_conv', 'min_separation', 'max_position_error',
                'max_heading_error_deg', 'max_abs_v', 'max_abs_omega', 'max_abs_phi',
                'controller', 'seed', 'num_robots'):
        assert key in summary
    assert summary['controller'] == 'pose' and summary['seed'] == 2 and summary['num_robots'] == 8
    assert 'formation_error' not in summary and not (out / 'fig6_formation_error.png').exists()
    for fig in ('fig2_trajectories.png', 'fig3_inter_robot_distances.png',
                'fig4_goal_distances.png'):
        assert (out / fig).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert summary['converged'] and summary['collisions'] == 0       # seed 2 docks in 40 s
    assert r.stdout.startswith('pose: 1/1 converged')
    assert 't =' in r.stderr                                   # progress lines


def test_a_moving_formation_reports_its_slot_errors_and_draws_them(tmp_path):
    r = sim('--formation-path', '0,0;20,0;20,20', '--formation-speed', '0.8',
            '--formation-radius', '5', '--num-robots', '4', '--duration', '70',
            '--settle-time', '1', '--out', str(tmp_path))
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / 'summary.json').read_text())
    error = summary['formation_error']
    assert summary['converged'] and summary['collisions'] == 0
    assert 15.0 <= error['capture_time'] < 40.0 and error['slot']['p95'] < 0.15
    assert error['slot']['max'] < error['capture_distance'] and error['shape']['max'] < 1.0
    tracking = error['tracking']
    assert error['capture_time'] <= tracking['time'] and tracking['slot']['max'] < 0.05
    assert (tmp_path / 'fig6_formation_error.png').read_bytes()[:4] == b'\x89PNG'


def test_a_run_that_ends_before_the_centre_sets_off_draws_its_figures(tmp_path):
    r = sim('--formation-path', '0,0;20,0', '--formation-start', '50', '--num-robots', '4',
            '--formation-radius', '5', '--duration', '2', '--out', str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / 'summary.json').read_text())['formation_error'] is None
    assert (tmp_path / 'fig6_formation_error.png').read_bytes()[:4] == b'\x89PNG'


@pytest.mark.parametrize('settle, end', [(0.0, 'duration'), (2.0, 'converged')])
def test_a_run_with_a_settle_time_ends_once_the_team_has_held_its_goals(settle, end):
    """settle_time 2 s: seed 1 ends 2 s after t_conv (one sample at most later); 0: at 30 s."""
    cfg = params.validate({'seed': 1, 'duration': 30.0, 'settle_time': settle})
    summary = simulator.run(cfg)
    assert summary['converged'] and summary['end'] == end
    stop = cfg.duration if settle == 0.0 else summary['t_conv'] + settle
    assert stop <= summary['t_end'] + 1e-9 < stop + cfg.period + 1e-9


def test_summary_is_recomputed_from_the_trajectory(pose_run):
    """
    summary.json agrees with measures recomputed here from trajectory.csv alone.

    Brute force over every sample and pair, with none of Metrics' code: the tolerances
    (1 cm, 1 deg, 0.1 m) as the README states them, the goals the polygon of math S5.
    """
    out, _ = pose_run
    with open(out / 'trajectory.csv') as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ['t', 'robot', 'x', 'y', 'theta', 'phi', 'v', 'omega']
    data = np.array(rows[1:], dtype=float).reshape(-1, 8, 8)      # (samples, robots, column)
    assert len(data) == 40 * 50 + 1
    t, xy, theta = data[:, 0, 0], data[:, :, 2:4], data[:, :, 4]
    gap = np.linalg.norm(xy[:, :, None, :] - xy[:, None, :, :], axis=-1)
    gap[:, np.arange(8), np.arange(8)] = np.inf
    heading = 2.0 * np.pi * np.arange(8) / 8    # goal i at pi/2 - heading on the 10 m circle
    goal_xy = 10.0 * np.column_stack([np.sin(heading), np.cos(heading)])
    position_error = np.linalg.norm(xy - goal_xy, axis=-1)
    heading_error = np.degrees(np.abs(np.angle(np.exp(1j * (theta - heading)))))
    inside = np.all((position_error <= 0.01) & (heading_error <= 1.0), axis=1)
    outside = np.flatnonzero(~inside)
    t_conv = t[outside[-1] + 1] if inside[-1] else None
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['converged'] == bool(inside[-1])
    assert summary['t_conv'] == pytest.approx(t_conv, abs=1e-6)
    assert summary['min_separation'] == pytest.approx(gap.min(), abs=1e-7)
    assert summary['collisions'] == len(np.argwhere(np.triu(gap.min(axis=0) < 0.1)))
    assert summary['max_position_error'] == pytest.approx(position_error[-1].max(), abs=1e-7)
    assert summary['max_heading_error_deg'] == pytest.approx(heading_error[-1].max(), abs=1e-5)
    for key, column in (('max_abs_phi', 5), ('max_abs_v', 6), ('max_abs_omega', 7)):
        assert summary[key] == pytest.approx(np.abs(data[:, :, column]).max(), abs=1e-7)


def test_simulator_is_deterministic_for_a_seed(tmp_path):
    cfg = params.validate({'seed': 5, 'duration': 10})
    a = simulator.run(cfg, tmp_path / 'a' if (tmp_path / 'a').mkdir() is None else None,
                      plots=False)
    b = simulator.run(cfg, tmp_path / 'b' if (tmp_path / 'b').mkdir() is None else None,
                      plots=False)
    assert (tmp_path / 'a' / 'trajectory.csv').read_bytes() == \
        (tmp_path / 'b' / 'trajectory.csv').read_bytes()
    for key in ('min_separation', 'max_position_error', 'converged', 't_conv'):
        assert a[key] == b[key]
    c = simulator.run(params.validate({'seed': 6, 'duration': 10}))
    assert c['min_separation'] != a['min_separation']


def test_a_batch_with_animate_animates_each_seed(tmp_path):
    r = sim('--seeds', '0:2', '--num-robots', '2', '--duration', '1', '--no-figures',
            '--animate', '--jobs', '1', '--out', str(tmp_path))
    assert r.returncode == 0, r.stderr
    for seed in (0, 1):
        assert len(list((tmp_path / f'seed_{seed}').glob('run.*'))) == 1


def test_batch_writes_seeds_csv_and_tally(tmp_path):
    r = sim('--controller', 'paper', '--seeds', '0:3', '--duration', '5', '--no-figures',
            '--out', str(tmp_path))
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / 'seeds.csv')))
    assert [int(row['seed']) for row in rows] == [0, 1, 2]
    assert r.stdout.strip().startswith('paper: 0/3 converged')
    for row in rows:                           # each row is that seed's own summary
        summary = json.loads((tmp_path / f"seed_{row['seed']}" / 'summary.json').read_text())
        assert summary['seed'] == int(row['seed']) and summary['controller'] == 'paper'
        assert float(row['min_separation']) == pytest.approx(summary['min_separation'])
        assert row['converged'] == str(summary['converged'])
    assert len({row['min_separation'] for row in rows}) == 3   # three different scenarios


def test_a_batch_with_a_map_and_an_intruder_tallies_their_clearance_and_contacts(tmp_path):
    r = sim('--map', 'config/maps/pillars.yaml', '--intruder=-10,0,0,1', '--seeds', '0:2',
            '--duration', '3', '--no-figures', '--out', str(tmp_path), cwd=ROOT)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(tmp_path / 'seeds.csv')))
    summaries = [json.loads((tmp_path / f'seed_{k}' / 'summary.json').read_text())
                 for k in (0, 1)]
    for key in ('min_obstacle_clearance', 'min_intruder_distance'):
        assert [float(row[key]) for row in rows] == pytest.approx([s[key] for s in summaries])
        least = min(s[key] for s in summaries)
        name = key.replace('min_', 'min ').replace('_', ' ')
        assert f'{name} {least:.3f} m' in r.stdout
    assert '0 with obstacle contact' in r.stdout and '0 with intruder contact' in r.stdout


def test_chained_model_from_the_command_line(tmp_path):
    r = sim('--model', 'chained', '--controller', 'chained', '--chain-states', '5',
            '--duration', '5', '--no-figures', '--out', str(tmp_path))
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['model'] == 'chained' and summary['max_abs_v'] <= 2.0
    t, poses, phi, u = read_trajectory(tmp_path / 'trajectory.csv')
    assert len(t) == 5 * 50 + 1 and poses.shape == (len(t), 8, 3)
    from formation_control.core.scenario import from_config
    start = from_config(params.validate({}))         # x = z1, y = zn start at the scenario's
    np.testing.assert_allclose(poses[0, :, :2], start[:, :2], atol=1e-9)
    assert np.abs(u).max() <= 2.0 + 1e-12


@pytest.mark.parametrize('args, needle', [
    (['--controller', 'magic'], '--controller'),
    (['--num-robots', '1'], 'num_robots'),
    (['--duration', '-5'], 'duration'),
    (['--seeds', '5:2'], '--seeds'),
    (['--model', 'chained', '--controller', 'pose'], 'controller'),
    (['--num-robots', '64'], 'formation_radius'),     # goals 0.98 m apart: unreachable
    (['--formation-path', '0,0;5'], '--formation-path'),
    (['--formation-path', '0,0;6,0;6,6', '--formation-radius', '5'], "'formation_path'"),
    (['--formation-path', '0,0;30,0;30,30', '--formation-radius', '5', '--formation-speed',
      '1.5'], "'formation_speed'"),
])
def test_bad_input_is_one_clear_line(tmp_path, args, needle):
    r = sim(*args, '--out', str(tmp_path))
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and 'error' in lines[0], r.stderr


def test_malformed_yaml_is_one_clear_line(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**:\n  ros__parameters:\n    gain_c: [1, 2\n')
    r = sim('--config', str(bad), '--out', str(tmp_path))
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and 'malformed YAML' in lines[0] and str(bad) in lines[0]
    wrong = tmp_path / 'wrong.yaml'
    wrong.write_text('/**:\n  ros__parameters:\n    bump_a: 2.0\n')
    r = sim('--config', str(wrong), '--out', str(tmp_path))
    assert r.returncode != 0 and 'bump_a' in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_shipped_config_is_the_default_scenario():
    cfg = params.load('config/formation.yaml')
    assert cfg.values == params.Config().values


def test_initial_poses_respect_disc_and_separation():
    from formation_control.core.scenario import initial_poses
    p = initial_poses(32, 2.0, 0.2, 7)
    assert np.all(np.hypot(p[:, 0], p[:, 1]) <= 2.0)
    d = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=-1) + np.eye(32) * 9
    assert d.min() >= 0.2
    assert np.all((p[:, 2] > -np.pi) & (p[:, 2] <= np.pi))
    with pytest.raises(params.ConfigError, match='init_radius'):
        initial_poses(100, 0.1, 0.2, 0)


def test_a_map_run_keeps_the_margin_from_the_obstacles_and_reports_it(tmp_path):
    code = cli.main(['--map', 'config/maps/pillars.yaml', '--duration', '20', '--out',
                     str(tmp_path), '--no-figures'])
    assert code == 0
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['map'] == 'config/maps/pillars.yaml'
    assert summary['min_obstacle_clearance'] >= params.validate({}).safety_margin
    assert cli.main(['--map', str(tmp_path / 'none.yaml'), '--out', str(tmp_path / 'x')]) == 2
    assert not (tmp_path / 'x').exists()                      # refused before writing


def test_jittered_holds_are_seeded_and_within_one_to_j_periods():
    cfg = params.validate({'hold_jitter': 5.0, 'duration': 20.0, 'seed': 4})
    times, holds = simulator.sample_times(cfg)
    assert times[0] == 0.0 and times[-1] == 20.0 and len(times) == len(holds)
    gaps = np.diff(times)
    assert np.all(gaps[:-1] >= cfg.period) and np.all(gaps <= 5.0 * cfg.period)
    assert 2.5 < np.mean(gaps) / cfg.period < 3.5            # uniform on [1, 5]: mean 3
    assert simulator.sample_times(cfg) == (times, holds)
    assert simulator.sample_times(params.validate({'hold_jitter': 5.0, 'duration': 20.0,
                                                   'seed': 5}))[0] != times
    plain, _ = simulator.sample_times(params.validate({'duration': 20.0}))
    assert plain == [k * cfg.period for k in range(1001)]


def test_a_jittered_run_keeps_the_bounds_and_records_its_holds():
    sim = simulator.Simulation(params.validate({'hold_jitter': 5.0, 'duration': 10.0}))
    for k in range(sim.steps + 1):
        _, _, phi, _ = sim.step(k)
        assert np.all(np.abs(phi) < sim.cfg.max_steering)
    s = sim.summary()
    assert s['hold_jitter'] == 5.0 and s['collisions'] == 0
    assert sim.steps < 10.0 * sim.cfg.rate_hz / 2                # about a third of the samples


PILLARS = str(ROOT / 'config' / 'maps' / 'pillars.yaml')


@pytest.mark.parametrize('over, seeds', [
    ({'duration': 12.0}, [0, 3, 603]),
    ({'duration': 8.0, 'stage_path': 'reeds_shepp'}, [1, 2]),
    ({'duration': 8.0, 'intruder': [-10.0, 0.0, 0.0, 1.0]}, [0, 4]),
    ({'duration': 8.0, 'map': PILLARS, 'num_robots': 4}, [0, 1]),
    ({'duration': 2.0, 'num_robots': 32, 'formation_radius': 20.0, 'init_radius': 2.0}, [0, 1]),
    ({'duration': 12.0, 'num_robots': 4, 'formation_radius': 5.0, 'formation_start': 2.0,
      'formation_path': [0.0, 0.0, 20.0, 0.0, 20.0, 20.0]}, [0, 1]),
], ids=['paper', 'shortest car path', 'intruder', 'map', 'teams of 32 (k-d tree)',
        'moving formation'])
def test_a_batch_drives_each_seed_exactly_as_it_runs_alone(tmp_path, over, seeds):
    """Teams stepped together (Simulation with seeds) never sense each other: bit for bit."""
    cfg = params.validate(over)
    together = [tmp_path / f'batch_{s}' for s in seeds]
    for folder in together:
        folder.mkdir()
    summaries = simulator.run_seeds(cfg, seeds, [str(f) for f in together], plots=False)
    for seed, folder, summary in zip(seeds, together, summaries):
        (tmp_path / f'alone_{seed}').mkdir()
        alone = simulator.run(params.validate({**over, 'seed': seed}),
                              str(tmp_path / f'alone_{seed}'), plots=False)
        assert (folder / 'trajectory.csv').read_bytes() == \
            (tmp_path / f'alone_{seed}' / 'trajectory.csv').read_bytes()
        timing = {'wall_time_s', 'real_time_factor', 'batch'}
        assert {k: summary[k] for k in alone if k not in timing} == \
            {k: alone[k] for k in alone if k not in timing}
        assert summary['batch'] == len(seeds) and alone['batch'] == 1


def test_a_batch_of_jittered_runs_is_refused_naming_the_parameter():
    with pytest.raises(params.ConfigError, match='hold_jitter'):
        simulator.Simulation(params.validate({'hold_jitter': 3.0}), seeds=[0, 1])


@pytest.mark.parametrize('count, jobs, most', [(100, 2, 32), (1000, 2, 32), (7, 3, 32),
                                               (5, 2, 1), (1, 1, 32), (65, 2, 16)])
def test_a_sweep_splits_into_equal_batches_the_processes_share_evenly(count, jobs, most):
    seeds = list(range(10, 10 + count))
    groups = cli.chunks(seeds, jobs, most)
    assert [s for g in groups for s in g] == seeds          # every seed once, in order
    sizes = [len(g) for g in groups]
    assert max(sizes) <= most and all(n == sizes[0] for n in sizes[:-1])   # the last: fewer
    assert len(groups) % jobs == 0 or sizes == [1] * count   # as many per process
    assert len(groups) <= jobs * -(-count // (jobs * most))          # no more than needed


def test_the_trajectory_rows_are_numpys_text_format(tmp_path):
    """The writer's rows are np.savetxt's of the same columns and formats, byte for byte."""
    rng = np.random.default_rng(3)
    poses, phi, u = rng.normal(0.0, 30.0, (5, 3)), rng.normal(size=5), rng.normal(size=(5, 2))
    poses[0, 1], u[2, 0] = -0.0, 1e-12
    with TrajectoryWriter(tmp_path / 'a.csv') as writer:
        writer.write(12.34567, poses, phi, u)
    block = np.column_stack([np.full(5, 12.34567), np.arange(5), poses, phi, u])
    with open(tmp_path / 'b.csv', 'w', newline='') as fh:
        fh.write(','.join(TRAJECTORY_COLUMNS) + '\n')
        np.savetxt(fh, block, fmt=['%.4f', '%d'] + ['%.9f'] * 6, delimiter=',')
    assert (tmp_path / 'a.csv').read_bytes() == (tmp_path / 'b.csv').read_bytes()
