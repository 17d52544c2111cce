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

"""Bad input, faults and shutdown, with real processes (each test in its own ROS domain)."""
import json
import os
import signal
import subprocess
import sys
import time

import executables
from executables import AGENT_MODULE, SUPERVISOR_MODULE
from geometry_msgs.msg import Pose2D
import numpy as np
import pytest
from ros_harness import agent, Probe, processes_in_domain, stop
import yaml

pytestmark = pytest.mark.ros     # real ROS 2 processes

LAUNCH = executables.find('formation-launch')


@pytest.fixture
def probe(ros_env):
    p = Probe(ros_env)
    yield p
    p.close()


def agent_output(proc):
    stop(proc)
    return proc.stdout.read()


# -- bad input --------------------------------------------------------------------------
@pytest.mark.parametrize('args, needle', [
    (['-p', 'sensing_radius:=0.0'], "'sensing_radius'"),
    (['-p', 'bump_a:=1.5', '-p', 'bump_b:=1.5'], "'bump_a'"),
    (['-p', 'bump_p:=1'], "'bump_p'"),
    (['-p', 'rate_hz:=0.0'], "'rate_hz'"),
    (['-p', 'robot_id:=8'], "'robot_id'"),
    (['-p', 'controller:=magic'], "'controller'"),
    (['-p', 'initial_pose:=[1.0,2.0]'], "'initial_pose'"),
    (['-p', 'bump_p:=2.5'], "'bump_p'"),
])
def test_a_bad_parameter_stops_the_node_with_one_line(ros_env, args, needle):
    r = subprocess.run([sys.executable, '-m', AGENT_MODULE, '--ros-args',
                        *args], env=ros_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and 'allowed' in lines[0], r.stderr


@pytest.mark.parametrize('config, needle', [
    ('/**:\n  ros__parameters:\n    gain_c: [1, 2\n', 'malformed YAML'),
    ('/**:\n  ros__parameters:\n    formation: poses\n    formation_poses: [0.0, 0.0, 0.0]\n',
     'formation_poses'),
    ('/**:\n  ros__parameters:\n    sensing_radius: -1.0\n', 'sensing_radius'),
    # 40 agent processes and the supervisor: more than LOCALHOST discovery finds (math S7)
    ('/**:\n  ros__parameters:\n    num_robots: 40\n', 'allowed --agents-per-process >= 2'),
    # 64 goals on the default 10 m circle are 0.98 m apart, inside the barrier
    ('/**:\n  ros__parameters:\n    num_robots: 64\n', "'formation_radius' = 10"),
])
def test_the_launcher_checks_the_configuration_before_starting_anything(tmp_path, ros_env,
                                                                        config, needle):
    path = tmp_path / 'bad.yaml'
    path.write_text(config)
    r = subprocess.run([LAUNCH, '--config', str(path), '--out', str(tmp_path / 'run')],
                       env=ros_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    assert needle in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / 'run').exists()
    assert processes_in_domain(ros_env['ROS_DOMAIN_ID']) == {}


def test_a_neighbour_at_the_agents_own_position_never_makes_it_publish_non_finite(ros_env,
                                                                                  probe):
    """
    A neighbour pose equal to the robot's own (s = 0: the gradient is NaN).

    The agent holds still, says so once, keeps publishing finite poses and telemetry, and
    drives on once the neighbour is elsewhere.
    """
    from std_msgs.msg import Float64MultiArray
    probe.record('/robot_0/pose')
    probe.record('/robot_0/telemetry', Float64MultiArray)
    goal = probe.publisher('/robot_0/goal', latched=True)
    fake = probe.publisher('/robot_1/pose')
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0])
    try:
        assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20)
        goal.publish(Pose2D(x=8.0, y=0.0, theta=0.0))
        start = time.monotonic()
        while time.monotonic() - start < 2.0:          # exactly on top of robot 0
            fake.publish(Pose2D(x=0.0, y=0.0, theta=0.0))
            time.sleep(0.02)
        held = probe.messages('/robot_0/pose')[-1][1]
        start = time.monotonic()
        while time.monotonic() - start < 3.0:          # then far away
            fake.publish(Pose2D(x=-30.0, y=0.0, theta=0.0))
            time.sleep(0.02)
        assert proc.poll() is None
        poses = [m for _, m in probe.messages('/robot_0/pose')]
        telemetry = [m.data for _, m in probe.messages('/robot_0/telemetry')]
    finally:
        out = agent_output(proc)
    assert all(np.isfinite([m.x, m.y, m.theta]).all() for m in poses)
    assert all(np.isfinite(d).all() for d in telemetry)
    assert (held.x, held.y) == (0.0, 0.0)              # it held still on the bad input
    assert poses[-1].x > 0.5                           # and drove on afterwards
    assert len([line for line in out.splitlines() if 'non-finite input' in line]) == 1, out


def test_bad_neighbour_poses_are_ignored_counted_and_the_last_good_one_kept(ros_env, probe):
    probe.record('/robot_0/pose')
    goal = probe.publisher('/robot_0/goal', latched=True)
    fake = probe.publisher('/robot_1/pose')
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0])
    try:
        assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20)
        for _ in range(10):
            fake.publish(Pose2D(x=2.5, y=0.4, theta=0.0))
            time.sleep(0.05)
        goal.publish(Pose2D(x=8.0, y=0.0, theta=0.0))
        garbage = [Pose2D(x=float('nan'), y=0.0, theta=0.0), Pose2D(x=0.0, y=float('inf')),
                   Pose2D(x=2e6, y=0.0, theta=0.0)]
        start = time.monotonic()
        while time.monotonic() - start < 6.0:
            fake.publish(garbage[int((time.monotonic() - start) * 10) % 3])
            time.sleep(0.02)
        assert proc.poll() is None, 'the agent died on a bad message'
        path = np.array([[m.x, m.y] for _, m in probe.messages('/robot_0/pose')])
    finally:
        out = agent_output(proc)
    warnings = [line for line in out.splitlines() if 'ignored' in line]
    assert 1 <= len(warnings) <= 8, warnings          # at most about once a second for 6 s
    assert 'ignored so far' in warnings[-1]
    # the last good view, (2.5, 0.4), is kept, but a robot not heard for seconds may have
    # driven anywhere within c times that (math S4.4): the agent stops short and waits
    assert np.hypot(path[:, 0] - 2.5, path[:, 1] - 0.4).min() > 1.0
    waiting = path[-50:]                   # the last second of poses: standing still
    assert np.ptp(waiting, axis=0).max() < 1e-3, waiting


def test_a_non_finite_goal_is_rejected_and_the_previous_goal_stays(ros_env, probe):
    probe.record('/robot_0/pose')
    goal = probe.publisher('/robot_0/goal', latched=True)
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0])
    try:
        assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20)
        goal.publish(Pose2D(x=8.0, y=0.0, theta=0.0))
        time.sleep(1.0)
        goal.publish(Pose2D(x=float('nan'), y=1.0, theta=0.0))

        def arrived():
            m = probe.messages('/robot_0/pose')[-1][1]
            return np.hypot(m.x - 8.0, m.y) < 0.01
        assert probe.wait_for(arrived, 25), probe.messages('/robot_0/pose')[-1]
    finally:
        out = agent_output(proc)
    assert 'rejected' in out and 'keeping the previous goal' in out


def test_two_agents_with_one_robot_id_are_reported(tmp_path, ros_env):
    params = ['-p', 'num_robots:=2', '-p', f"out_dir:={tmp_path / 'run'}", '-p', 'duration:=60.0']
    sup = subprocess.Popen([sys.executable, '-m', SUPERVISOR_MODULE,
                            '--ros-args', *params], env=ros_env, stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    twins = [agent(ros_env, 0, 2, [x, 0.0, 0.0]) for x in (-3.0, 3.0)]
    try:
        status = tmp_path / 'run' / 'status.json'

        def reported():
            try:
                return json.loads(status.read_text())['duplicate_ids'] == [0]
            except (OSError, ValueError, KeyError):
                return False
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not reported():
            time.sleep(0.2)
        assert reported()
    finally:
        stop(sup, *twins)
    assert 'duplicate robot_id 0' in sup.stdout.read()


# -- faults -----------------------------------------------------------------------------
def launch(env, out, *args):
    return subprocess.Popen([LAUNCH, '--out', str(out), *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def wait_status(folder, predicate, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            s = json.loads((folder / 'status.json').read_text())
            if predicate(s):
                return s
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    return None


def pid_of(domain, arg):
    """Return the pid of the process in ``domain`` with ``arg`` among its arguments."""
    for pid, (argv, _) in processes_in_domain(domain).items():
        if arg in argv:
            return pid
    return None


def agent_pid(domain, robot_id):
    return pid_of(domain, f'robot_id:={robot_id}')


def assert_silent_and_back(events, robots):
    """
    Each of ``robots`` was heard throughout or fell silent and came back, maybe repeatedly.

    After a kill -9 the survivors may fall silent for a while: Fast DDS's shared-memory
    transport can hold their writes to the dead process's port until its health check gives
    up (eProsima/Fast-DDS#5469). Seen in full suites on a slower machine: 0.5 s after the
    kill every robot silent at once, then the survivors lost and back up to three times in
    3.5 s; the supervisor's own stall guard had not fired.
    """
    for robot in robots:
        kinds = [e[2] for e in events if e[1] == robot]
        assert kinds == ['lost', 'back'] * (len(kinds) // 2), (robot, events)


def test_a_killed_agent_is_reported_lost_and_the_launcher_fails(tmp_path, ros_env):
    out = tmp_path / 'run'
    proc = launch(ros_env, out, '--num-robots', '3', '--duration', '12')
    try:
        assert wait_status(out, lambda s: s['started'] and s['t'] > 2.0, 60)
        victim = agent_pid(ros_env['ROS_DOMAIN_ID'], 1)
        os.kill(victim, signal.SIGKILL)
        killed = time.monotonic()
        lost = wait_status(out, lambda s: s['lost'] == [1], 10)
        # lost_after 0.5 s + the watch (0.6 s idle, 0.57 s measured); a loaded machine's slack
        assert lost is not None and time.monotonic() - killed < 3.0
        text, _ = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1
    assert 'robot 1 lost' in text and 'agent_1 was lost' in text
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['lost_robots'] == [1] and summary['collisions'] == 0
    events = summary['lost_events']
    assert [e[2] for e in events if e[1] == 1] == ['lost']
    assert_silent_and_back(events, [0, 2])


def test_a_stalled_supervisor_does_not_report_robots_lost(tmp_path, ros_env):
    """Frozen for 1.5 s (SIGSTOP), it finds old poses in its queue: its own stall, no one lost."""
    out = tmp_path / 'run'
    proc = launch(ros_env, out, '--num-robots', '3', '--duration', '10')
    try:
        assert wait_status(out, lambda s: s['started'] and s['t'] > 2.0, 60)
        supervisor = pid_of(ros_env['ROS_DOMAIN_ID'], SUPERVISOR_MODULE)
        os.kill(supervisor, signal.SIGSTOP)
        time.sleep(1.5)
        os.kill(supervisor, signal.SIGCONT)
        text, _ = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode in (0, 1), text               # 1: not converged in 10 s
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['lost_events'] == [] and summary['collisions'] == 0
    assert 'went silent' not in text


def kill_agent_2_at(ros_env, out, t, timeout, *args):
    """Launch with --restart, SIGKILL agent 2 once the run passed ``t`` [s]; the output."""
    proc = launch(ros_env, out, *args, '--restart')
    try:
        assert wait_status(out, lambda s: s['started'] and s['t'] > t, 60)
        os.kill(agent_pid(ros_env['ROS_DOMAIN_ID'], 2), signal.SIGKILL)
        text, _ = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc, text


def test_with_restart_a_killed_agent_rejoins_and_the_team_converges(tmp_path, ros_env):
    out = tmp_path / 'run'
    proc, text = kill_agent_2_at(ros_env, out, 4.0, 120, '--num-robots', '3', '--duration', '40')
    assert 'restarting agent_2' in text
    assert proc.returncode == 0, text
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['converged'] and summary['collisions'] == 0
    assert summary['lost_robots'] == []                      # back by the end
    assert summary['duplicate_ids'] == []                    # its dead publisher lingers
    # on record if the restart took longer than lost_after (0.5 s), as it may or may not
    events = summary['lost_events']
    assert_silent_and_back(events, [0, 1, 2])
    assert all(4.0 < e[0] for e in events)


def test_an_agent_killed_mid_path_and_restarted_takes_its_moving_slot_again(tmp_path, ros_env):
    """A moving formation: the restarted agent hears the latched path and its goal anew."""
    out, config = tmp_path / 'run', tmp_path / 'moving.yaml'
    config.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'num_robots': 3, 'formation_radius': 5.0, 'formation_start': 5.0,
        'formation_path': [0.0, 0.0, 30.0, 0.0], 'formation_speed': 0.8}}}))
    proc, text = kill_agent_2_at(ros_env, out, 15.0, 150, '--config', str(config),
                                 '--duration', '80', '--settle-time', '1')
    assert 'restarting agent_2' in text
    assert proc.returncode == 0, text
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['converged'] and summary['collisions'] == 0
    error = summary['formation_error']
    assert error['capture_time'] is not None and error['slot']['p95'] < 0.15, error


def test_sigterm_to_the_launcher_stops_cleanly_and_leaves_no_process(tmp_path, ros_env):
    out = tmp_path / 'run'
    proc = launch(ros_env, out, '--num-robots', '3', '--duration', '60')
    try:
        assert wait_status(out, lambda s: s['started'] and s['t'] > 2.0, 60)
        children = processes_in_domain(ros_env['ROS_DOMAIN_ID'])
        assert len(children) >= 4                       # the launcher, supervisor, 3 agents
        for argv, env in children.values():            # network confinement of every child
            assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
            assert env['ROS_DOMAIN_ID'] == ros_env['ROS_DOMAIN_ID']
        proc.send_signal(signal.SIGTERM)
        text, _ = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, text
    assert 'stop requested' in text
    assert (out / 'summary.json').exists()
    assert processes_in_domain(ros_env['ROS_DOMAIN_ID']) == {}
    rows = (out / 'goal_errors.csv').read_text().splitlines()
    assert len(rows) > 5 and all(len(r.split(',')) == len(rows[0].split(',')) for r in rows)


def test_a_killed_supervisor_loses_no_record_and_a_new_one_records_anew(tmp_path, ros_env, probe):
    folder = tmp_path / 'run'
    sup_args = [sys.executable, '-m', SUPERVISOR_MODULE, '--ros-args',
                '-p', 'num_robots:=2', '-p', f'out_dir:={folder}', '-p', 'duration:=60.0',
                '-p', 'formation:=poses', '-p', 'formation_poses:=[4.0,0.0,0.0,-4.0,0.0,3.14159]']
    probe.record('/robot_0/pose')
    agents = [agent(ros_env, 0, 2, [0.0, 1.0, 0.0]), agent(ros_env, 1, 2, [0.0, -1.0, 3.14159])]
    sup = subprocess.Popen(sup_args, env=ros_env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    try:
        assert wait_status(folder, lambda s: s['started'] and s['t'] > 2.0, 60)
        sup.kill()
        sup.wait()
        rows = (folder / 'goal_errors.csv').read_text().splitlines()
        assert len(rows) > 20 and all(len(r.split(',')) == 5 for r in rows)

        def arrived():
            heard = probe.messages('/robot_0/pose')
            return bool(heard) and np.hypot(heard[-1][1].x - 4.0, heard[-1][1].y) < 0.05
        assert probe.wait_for(arrived, 40), 'robot 0 stopped when the supervisor died'
        again = subprocess.Popen(sup_args, env=ros_env, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
        try:
            second = tmp_path / 'run.2'
            assert wait_status(second, lambda s: s['started'], 60)
        finally:
            stop(again)
        assert (folder / 'goal_errors.csv').read_text().splitlines()[:len(rows)] == rows
        # the old run's bag was rebuilt from its complete parts: at most the last 2 s lost
        from rosbags.highlevel import AnyReader
        with AnyReader([folder / 'bag']) as reader:
            stamps = [t for c, t, _ in reader.messages() if c.topic == '/robot_0/pose']
        recorded_s = float(rows[-1].split(',')[0])
        assert (stamps[-1] - stamps[0]) * 1e-9 > recorded_s - 2.5
    finally:
        stop(*agents)
        if sup.poll() is None:
            sup.kill()


def test_with_message_loss_and_delay_the_paper_scenario_still_converges(tmp_path, ros_env):
    """20 % of the neighbour poses dropped and the rest 50 ms late, in every agent."""
    cfg = tmp_path / 'lossy.yaml'
    cfg.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'debug_drop_fraction': 0.2, 'debug_delay': 0.05}}}))
    out = tmp_path / 'run'
    proc = launch(ros_env, out, '--config', str(cfg), '--num-robots', '8', '--seed', '0',
                  '--duration', '45')
    text, _ = proc.communicate(timeout=200)
    summary = json.loads((out / 'summary.json').read_text())
    assert proc.returncode == 0, text
    assert summary['converged'] and summary['collisions'] == 0
    assert 'debug_drop_fraction: 0.2' in (out / 'params.yaml').read_text()


def test_a_killed_launcher_takes_its_children_with_it(tmp_path, ros_env):
    """
    A killed launcher takes its children with it.

    Even SIGKILL, which the launcher cannot catch, leaves no orphan: each child asked the
    kernel for SIGTERM when its parent dies.
    """
    out = tmp_path / 'run'
    proc = launch(ros_env, out, '--num-robots', '2', '--duration', '60')
    assert wait_status(out, lambda s: s['started'], 60)
    assert len(processes_in_domain(ros_env['ROS_DOMAIN_ID'])) >= 3
    proc.kill()
    proc.wait()
    deadline = time.monotonic() + 10
    while processes_in_domain(ros_env['ROS_DOMAIN_ID']) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert processes_in_domain(ros_env['ROS_DOMAIN_ID']) == {}


def test_a_supervisor_that_dies_at_start_is_reported_with_its_last_error_line(
        tmp_path, ros_env):
    """A message package missing for the supervisor: the launcher prints the error."""
    fake = tmp_path / 'shadow' / 'visualization_msgs'
    fake.mkdir(parents=True)
    (fake / '__init__.py').write_text(
        "raise ImportError('visualization_msgs is missing (test)')\n")
    env = {**ros_env, 'PYTHONPATH': f"{fake.parent}:{ros_env.get('PYTHONPATH', '')}"}
    r = subprocess.run([LAUNCH, '--num-robots', '2', '--duration', '5', '--out',
                        str(tmp_path / 'run')], env=env, capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 1
    assert 'the supervisor exited with status 1: ImportError: visualization_msgs is missing' \
        in r.stderr, r.stderr
    assert processes_in_domain(ros_env['ROS_DOMAIN_ID']) == {}


def test_a_killed_world_stops_the_agents_and_fails_the_launcher(tmp_path, ros_env):
    """--plant external: the world dies mid-run; agents command zero, the launcher says why."""
    out = tmp_path / 'run'
    proc = launch(ros_env, out, '--num-robots', '3', '--duration', '30', '--plant', 'external')
    try:
        assert wait_status(out, lambda s: s['started'] and s['t'] > 2.0, 60)
        domain = ros_env['ROS_DOMAIN_ID']
        os.kill(pid_of(domain, 'formation_control.ros.world_node'), signal.SIGKILL)
        text, _ = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 1, text
    assert 'world failed (exit status -9)' in text
    for i in range(3):
        log = (out / 'logs' / f'agent_{i}.log').read_text()
        assert 'no odometry for 0.5 s (odom_timeout): commanding zero velocity' in log
    assert processes_in_domain(domain) == {}, 'something was left running'
