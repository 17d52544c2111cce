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
The distributed system through `formation-launch`: real processes, topic level.

Each test runs in its own ROS_DOMAIN_ID on loopback-only discovery.
"""
import contextlib
import json
import signal
import subprocess

import executables
from formation_control.core import formations, params
from formation_control.core.formation_path import FormationPath
from formation_control.sim import simulator
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParametersAtomically
from ros_harness import Probe
from rosbags.highlevel import AnyReader
import yaml

pytestmark = pytest.mark.ros     # real ROS 2 processes


def launch(env, out, *args, timeout=240):
    return subprocess.Popen([executables.command('formation-launch'), '--out', str(out), *args],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def finish(proc, timeout=240):
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return proc.returncode, out


def last_poses(bag, n):
    with AnyReader([bag]) as reader:
        last = {}
        for conn, _, raw in reader.messages():
            if conn.topic.endswith('/pose'):
                msg = reader.deserialize(raw, conn.msgtype)
                last[int(conn.topic.split('/')[1].split('_')[1])] = (msg.x, msg.y, msg.theta)
        counts = {c.topic: c.msgcount for c in reader.connections}
    return np.array([last[i] for i in range(n)]), counts


@pytest.fixture(scope='module')
def paper_run(tmp_path_factory):
    from formation_control.ros.launching.ros_env import private_domain_env
    out = tmp_path_factory.mktemp('paper') / 'run'
    proc = launch(private_domain_env(), out, '--num-robots', '8', '--seed', '0',
                  '--duration', '40')
    code, text = finish(proc)
    return out, code, text


def test_paper_scenario_converges_as_distributed_nodes(paper_run):
    out, code, text = paper_run
    assert code == 0, text
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['converged'] and summary['collisions'] == 0, summary
    assert summary['min_separation'] >= 0.1 and summary['lost_robots'] == []
    for fig in ('fig2_trajectories.png', 'fig3_inter_robot_distances.png',
                'fig4_goal_distances.png'):
        assert (out / fig).stat().st_size > 10_000
    assert 'at goal 8/8' in text and 'converged True' in text
    header = (out / 'distances.csv').read_text().splitlines()[0].split(',')
    assert header[0] == 't' and len(header) == 1 + 28
    # the records span the run; how many rows a loaded machine's ticks give is not asserted,
    # nor how late its last tick comes (a starved supervisor wrote its last row 1.4 s early)
    t = np.loadtxt(out / 'goal_errors.csv', delimiter=',', skiprows=1, usecols=0, ndmin=1)
    assert t[0] < 1.0 and t[-1] > summary['t_conv'] and t[-1] > 40 - 5.0
    assert np.all(np.diff(t) > 0.0)


def test_bag_is_readable_and_matches_the_simulator(paper_run):
    out, _, _ = paper_run
    final, counts = last_poses(out / 'bag', 8)
    # ~50 Hz on an idle machine; any count will do: the last poses must match the simulator
    assert all(counts[f'/robot_{i}/pose'] > 0 for i in range(8))
    assert all(counts[f'/robot_{i}/goal'] >= 1 for i in range(8))
    cfg = params.validate({'seed': 0, 'duration': 40})
    sim = simulator.Simulation(cfg)
    for k in range(sim.steps + 1):
        sim.step(k)
    np.testing.assert_allclose(final[:, :2], sim.loop.poses[:, :2], atol=0.05)
    dth = np.angle(np.exp(1j * (final[:, 2] - sim.loop.poses[:, 2])))
    assert np.abs(dth).max() < np.radians(2)


def test_every_agent_and_the_supervisor_report_on_diagnostics(paper_run):
    """Each robot's and the supervisor's DiagnosticStatus, recorded in the bag, at ~1 Hz."""
    out, _, _ = paper_run
    with AnyReader([out / 'bag']) as reader:
        conns = [c for c in reader.connections if c.topic == '/diagnostics']
        statuses = [s for c, _, raw in reader.messages(connections=conns)
                    for s in reader.deserialize(raw, c.msgtype).status]
    names = {s.name: s for s in statuses}
    assert set(names) == {f'formation_control: robot_{i}' for i in range(8)} | {
        'formation_control: supervisor'}
    assert all(names[f'formation_control: robot_{i}'].hardware_id == f'/robot_{i}'
               for i in range(8))
    counts = {n: sum(s.name == n for s in statuses) for n in names}
    assert min(counts.values()) >= 20              # a 40 s run, once a second (any load)
    assert all(s.level in (0, 1) for s in statuses)      # OK or WARN, no ERROR (rosbags: int)


def write_config(path, values):
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
    return path


def test_two_agents_head_on_pass_each_other(tmp_path, ros_env):
    """
    Facing each other 0.6 m apart, each with its goal 10 m behind the other.

    Each one's shortest car path runs through the other. Measured in the simulator: they
    close to 0.37 m, where the barrier's push balances the tracked stretch's pull (lam_t,
    math M18), and pass; the speed lemma alone bounds them at 0.17 m (the barrier cannot
    exceed the starting lam_t s^2 / 2), the safety filter at its margin (0.12 m). With
    DOCK's gain lam_d on the stretches instead they keep 0.6 m.
    """
    cfg = write_config(tmp_path / 'head_on.yaml', {
        'num_robots': 2, 'initial_poses': [-0.3, 0.0, 0.0, 0.3, 0.0, float(np.pi)],
        'formation': 'poses', 'formation_poses': [10.0, 0.0, 0.0, -10.0, 0.0, float(np.pi)]})
    code, text = finish(launch(ros_env, tmp_path / 'run', '--config', str(cfg),
                               '--duration', '75'))
    summary = json.loads((tmp_path / 'run' / 'summary.json').read_text())
    assert code == 0, text
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['min_separation'] >= 0.3


def set_formation(probe, **values):
    client = probe.node.create_client(SetParametersAtomically,
                                      '/supervisor/set_parameters_atomically')
    assert client.wait_for_service(timeout_sec=20)
    kinds = {str: (ParameterType.PARAMETER_STRING, 'string_value'),
             float: (ParameterType.PARAMETER_DOUBLE, 'double_value'),
             list: (ParameterType.PARAMETER_DOUBLE_ARRAY, 'double_array_value')}
    req = SetParametersAtomically.Request(parameters=[
        Parameter(name=k, value=ParameterValue(type=kinds[type(v)][0], **{kinds[type(v)][1]: v}))
        for k, v in values.items()])
    future = client.call_async(req)
    assert probe.wait_for(future.done, 20)
    return future.result().result


@contextlib.contextmanager
def launched(ros_env, out, *args):
    """Yield formation-launch's process and a probe node; both end with the block."""
    proc, probe = launch(ros_env, out, *args), Probe(ros_env)
    try:
        yield proc, probe
    finally:
        probe.close()
        if proc.poll() is None:
            proc.kill()


def status_of(folder):
    """Return the run's status.json, {} while there is none (or it is being written)."""
    try:
        return json.loads((folder / 'status.json').read_text())
    except (OSError, ValueError):
        return {}


def test_a_formation_change_at_run_time_re_forms_the_team(tmp_path, ros_env):
    cfg = write_config(tmp_path / 'four.yaml', {'num_robots': 4, 'formation_radius': 5.0})
    run = tmp_path / 'run'
    with launched(ros_env, run, '--config', str(cfg), '--duration', '60') as (proc, probe):
        assert probe.wait_for(lambda: status_of(run).get('converged_robots') == 4, 50), \
            'the polygon was not reached'
        bad = set_formation(probe, formation='magic')
        assert not bad.successful and 'formation' in bad.reason
        close = set_formation(probe, formation='line', formation_spacing=1.0)  # < bump_b
        assert not close.successful and "'formation_spacing'" in close.reason
        assert 'allowed >= 1.5' in close.reason
        ok = set_formation(probe, formation='line', formation_spacing=3.0)
        assert ok.successful, ok.reason
        code, text = finish(proc)
    summary = json.loads((run / 'summary.json').read_text())
    assert code == 0, text
    assert summary['formation'] == 'line' and summary['converged'], summary
    final, _ = last_poses(run / 'bag', 4)
    np.testing.assert_allclose(np.sort(final[:, 0]), [-4.5, -1.5, 1.5, 4.5], atol=0.02)
    np.testing.assert_allclose(final[:, 1], 0.0, atol=0.02)


def test_a_path_changed_at_run_time_is_followed_from_where_the_team_is(tmp_path, ros_env):
    """A moving formation turned left mid-path; a turn too tight is refused by name."""
    cfg = write_config(tmp_path / 'moving.yaml', {
        'num_robots': 3, 'formation_radius': 5.0, 'formation_start': 3.0,
        'formation_path': [0.0, 0.0, 60.0, 0.0], 'formation_speed': 0.8})
    run = tmp_path / 'run'
    with launched(ros_env, run, '--config', str(cfg), '--duration', '90', '--settle-time',
                  '1') as (proc, probe):
        assert probe.wait_for(lambda: status_of(run).get('t', 0.0) > 12.0, 60), \
            'the run did not start'
        tight = set_formation(probe, formation_path=[8.0, 0.0, 14.0, 0.0, 14.0, 6.0])
        assert not tight.successful and "'formation_path' is invalid: its turn" in tight.reason
        ok = set_formation(probe, formation_path=[8.0, 0.0, 28.0, 0.0, 28.0, 20.0])
        assert ok.successful, ok.reason
        code, text = finish(proc)
    summary = json.loads((run / 'summary.json').read_text())
    assert code == 0, text
    assert summary['converged'] and summary['collisions'] == 0, summary
    final, counts = last_poses(run / 'bag', 3)
    turned = FormationPath.of([8.0, 0.0, 28.0, 0.0, 28.0, 20.0], 0.8)
    ends = turned.end_slots(formations.polygon(3, 5.0)[:, :2])
    np.testing.assert_allclose(final[:, :2], ends[:, :2], atol=0.02)
    assert counts['/formation/path'] == 2          # the path, then the changed one
    assert summary['formation_error']['capture_time'] is not None
    assert {'path', 'slots'} <= marker_namespaces(run / 'bag')       # RViz draws them


def marker_namespaces(bag):
    """Return every marker namespace of the last /formation/markers array in ``bag``."""
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == '/formation/markers']
        *_, (conn, _, raw) = reader.messages(connections=conns)
        return {m.ns for m in reader.deserialize(raw, conn.msgtype).markers}


def test_several_agents_per_process_converge(tmp_path, ros_env):
    """
    --agents-per-process: two processes of two agent nodes each, one executor each.

    With --settle-time 3 the run ends 3 s after the team converged (within a record sample).
    """
    cfg = write_config(tmp_path / 'four.yaml', {'num_robots': 4, 'formation_radius': 5.0})
    code, text = finish(launch(ros_env, tmp_path / 'run', '--config', str(cfg),
                               '--agents-per-process', '2', '--duration', '30',
                               '--settle-time', '3'))
    assert code == 0, text
    assert '4 agents in 2 processes' in text
    summary = json.loads((tmp_path / 'run' / 'summary.json').read_text())
    assert summary['converged'] and summary['end'] == 'converged', summary
    assert summary['t_conv'] + 3.0 <= summary['t_end'] < summary['t_conv'] + 3.5, summary
    logs = sorted(p.name for p in (tmp_path / 'run' / 'logs').iterdir())
    assert logs == ['agents_0_1.log', 'agents_2_3.log', 'supervisor.log']


def test_a_team_started_in_parts_converges(tmp_path, ros_env):
    """
    The supervisor alone, and two launchers of half the agents each, in one domain.

    As on three computers (README, "Running on several computers"), here on one loopback:
    the supervisor waits for the whole team, the team converges, and the agent launchers,
    which have no supervisor of their own, run until they are stopped.
    """
    import signal
    cfg = write_config(tmp_path / 'four.yaml', {'num_robots': 4, 'formation_radius': 5.0})
    halves = [launch(ros_env, tmp_path / f'agents_{a}', '--config', str(cfg), '--robots', r,
                     '--no-supervisor') for a, r in ((0, '0:2'), (2, '2:4'))]
    try:
        sup = launch(ros_env, tmp_path / 'sup', '--config', str(cfg), '--duration', '40',
                     '--supervisor-only')
        code, text = finish(sup)
        assert all(h.poll() is None for h in halves), 'an agent launcher ended on its own'
        for h in halves:
            h.send_signal(signal.SIGINT)
        ends = [finish(h, timeout=60) for h in halves]
    finally:
        for h in halves:
            if h.poll() is None:
                h.kill()
    assert code == 0, text
    summary = json.loads((tmp_path / 'sup' / 'summary.json').read_text())
    assert summary['converged'] and summary['collisions'] == 0 and summary['lost_robots'] == []
    for (rc, out), first in zip(ends, (0, 2)):
        assert rc == 0, out
        assert '2 of 4 agents in 2 processes, ROS_DOMAIN_ID' in out
        assert f'agents of robots {first}..{first + 1} running' in out


def test_an_external_plant_team_converges_through_the_world_node(tmp_path, ros_env):
    """--plant external: the world simulates the cars behind odom / cmd_vel and owns /clock."""
    cfg = write_config(tmp_path / 'four.yaml', {'num_robots': 4, 'formation_radius': 5.0})
    code, text = finish(launch(ros_env, tmp_path / 'run', '--config', str(cfg),
                               '--agents-per-process', '2', '--plant', 'external',
                               '--duration', '30'))
    assert code == 0, text
    assert '+ supervisor + world' in text
    summary = json.loads((tmp_path / 'run' / 'summary.json').read_text())
    assert summary['converged'] and summary['collisions'] == 0
    world_log = (tmp_path / 'run' / 'logs' / 'world.log').read_text()
    assert 'publishing /clock' in world_log
    agents_log = (tmp_path / 'run' / 'logs' / 'agents_0_1.log').read_text()
    assert agents_log.count('odometry received: driving') == 2


def test_robots_of_their_own_driver_on_wall_time_converge_without_a_world(tmp_path, ros_env):
    """
    --plant external --world none: no world node, every node on wall time.

    The robots' driver is a stand-in that publishes no /clock: formation-world started by
    hand, on its own wall clock (publish_clock false), as a real driver would be.
    """
    driver = subprocess.Popen([executables.command('formation-world'), '--ros-args',
                               '-p', 'num_robots:=3', '-p', 'plant:=external'],
                              env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True)
    try:
        code, text = finish(launch(ros_env, tmp_path / 'run', '--num-robots', '3',
                                   '--plant', 'external', '--world', 'none',
                                   '--duration', '25'))
    finally:
        driver.send_signal(signal.SIGINT)
        driver.communicate(timeout=60)
    assert code == 0, text
    assert '+ supervisor,' in text                                  # and no world
    assert 'use_sim_time' not in (tmp_path / 'run' / 'params.yaml').read_text()
    assert not (tmp_path / 'run' / 'logs' / 'world.log').exists()
    summary = json.loads((tmp_path / 'run' / 'summary.json').read_text())
    assert summary['converged'] and summary['collisions'] == 0


def test_racecars_on_the_bullet_engine_dock_and_the_supervisor_counts_what_pybullet_saw(
        tmp_path, ros_env):
    """
    formation-launch --world bullet: four racecars in pybullet, in lockstep, dock.

    The supervisor's collisions (bodies, M19) and pybullet's own contact points agree: none.
    (Measured: t_conv 22.2 s; three racecars of seed 0 end with one 2 cm off at 30 s.)
    """
    out = tmp_path / 'bullet'
    code, text = finish(launch(ros_env, out, '--config', 'config/racecar.yaml',
                               '--num-robots', '4', '--plant', 'external', '--world', 'bullet',
                               '--lockstep', '--duration', '40'), timeout=400)
    assert code == 0, text
    summary = json.loads((out / 'summary.json').read_text())
    world = (out / 'logs' / 'world.log').read_text()
    assert summary['converged'] and summary['collisions'] == 0, summary
    assert '(bullet engine)' in world and 'body contacts (pybullet): 0' in world, world


def test_two_lockstep_runs_of_one_seed_write_identical_records(tmp_path, ros_env):
    """--lockstep: the world steps once every command is in; the records match byte for byte."""
    cfg = write_config(tmp_path / 'four.yaml', {'num_robots': 4, 'formation_radius': 5.0})
    runs = [tmp_path / 'first', tmp_path / 'second']
    for out in runs:
        code, text = finish(launch(ros_env, out, '--config', str(cfg), '--plant', 'external',
                                   '--lockstep', '--realtime-factor', '3', '--duration', '20'))
        assert code == 0, text
    for name in ('distances.csv', 'goal_errors.csv', 'summary.json'):
        first, second = ((out / name).read_bytes() for out in runs)
        assert first == second, name
    rows = (runs[0] / 'distances.csv').read_text().splitlines()
    assert len(rows) == 1 + 20 * 20 - 1         # every 20 Hz sample of the 20 s, from the steps
    assert 'in lockstep' in (runs[0] / 'logs' / 'world.log').read_text()
