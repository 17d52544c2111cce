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

"""One agent process against test-side publishers and subscribers (topic level)."""
from executables import SUPERVISOR_MODULE
from geometry_msgs.msg import Pose2D
import numpy as np
import pytest
from ros_harness import agent, Probe, stop

pytestmark = pytest.mark.ros     # real ROS 2 processes

GOAL = Pose2D(x=8.0, y=0.0, theta=0.0)     # STAGE toward (5, 0), then DOCK


@pytest.fixture
def probe(ros_env):
    p = Probe(ros_env)
    yield p
    p.close()


def drive(ros_env, probe, neighbour=None, seconds=9.0, **params):
    """
    Drive robot 0 of 2 from the origin to GOAL; return the poses it published moving.

    Optionally a fake robot 1 is held still at ``neighbour``.
    """
    probe.record('/robot_0/pose')
    goal_pub = probe.publisher('/robot_0/goal', latched=True)
    fake_pub = probe.publisher('/robot_1/pose')
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0], **params)
    try:
        assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20), 'no pose published'
        goal_pub.publish(GOAL)
        fake = Pose2D(x=float(neighbour[0]), y=float(neighbour[1]), theta=np.pi / 2) \
            if neighbour is not None else None
        start = len(probe.messages('/robot_0/pose'))

        def moving_long_enough():
            if fake is not None:
                fake_pub.publish(fake)
            return len(probe.messages('/robot_0/pose')) - start > seconds * 50
        probe.wait_for(moving_long_enough, seconds + 20)
    finally:
        stop(proc)
    xy = np.array([[m.x, m.y, m.theta] for _, m in probe.messages('/robot_0/pose')])
    moved = np.flatnonzero(np.hypot(xy[:, 0], xy[:, 1]) > 1e-9)
    return xy[moved[0] - 1:]


def test_agent_publishes_its_pose_every_tick_never_faster_than_the_rate(ros_env, probe):
    """
    The pose comes once per control tick: at most rate_hz (50 Hz), whatever the machine.

    A loaded machine may tick later, so no lower bound is asserted beyond "it keeps coming".
    """
    probe.record('/robot_3/pose')
    proc = agent(ros_env, 3, 4, [1.0, 2.0, 0.5])
    try:
        assert probe.wait_for(lambda: len(probe.messages('/robot_3/pose')) > 10, 20)
        first = len(probe.messages('/robot_3/pose'))
        probe.wait_for(lambda: False, 3.0)
        got = probe.messages('/robot_3/pose')[first:]
    finally:
        stop(proc)
    assert len(got) >= 2
    rate = (len(got) - 1) / (got[-1][0] - got[0][0])
    assert rate < 50.0 * 1.1, rate
    # no goal yet: it holds still at its initial pose
    assert all((m.x, m.y, m.theta) == (1.0, 2.0, 0.5) for _, m in got)


def test_agent_drives_to_a_goal_sent_on_its_goal_topic(ros_env, probe):
    path = drive(ros_env, probe, seconds=14.0)
    end = path[-1]
    assert np.hypot(end[0] - GOAL.x, end[1] - GOAL.y) < 0.05, end
    assert abs(end[2]) < np.radians(2)


def path_gap(a, b):
    """Return the largest distance from a point of path ``a`` to the polyline ``b``."""
    p, q = b[:-1, None, :2], b[1:, None, :2]
    seg = q - p
    t = np.clip(np.sum((a[None, :, :2] - p) * seg, -1) / np.maximum(np.sum(seg * seg, -1), 1e-12),
                0, 1)
    nearest = p + t[..., None] * seg
    return np.linalg.norm(a[None, :, :2] - nearest, axis=-1).min(axis=0).max()


def test_a_neighbour_inside_the_radius_deflects_outside_changes_nothing(ros_env, probe):
    """
    A neighbour within R deflects the robot; one outside R, though within the barrier, not.

    With R = 1.2 m below the barrier's reach b = 1.5 m, a neighbour 1.3 m beside the path
    would push the robot if it were sensed. The dynamics follow the clock, so two runs
    differ by timing jitter only (~mm).
    """
    alone = drive(ros_env, probe, seconds=5.0, sensing_radius=1.2)
    assert np.abs(alone[:, 1]).max() < 1e-9          # alone: a straight run along y = 0
    near = drive(ros_env, probe, neighbour=(2.5, 0.4), seconds=5.0, sensing_radius=1.2)
    gap = np.hypot(near[:, 0] - 2.5, near[:, 1] - 0.4)
    assert gap.min() >= 0.1
    assert np.linalg.norm(near[-1, :2] - alone[-1, :2]) > 0.1   # the neighbour changed the run
    far = drive(ros_env, probe, neighbour=(2.5, 1.3), seconds=5.0, sensing_radius=1.2)
    assert np.abs(far[:, 1]).max() < 1e-9              # outside R: never sensed, still straight
    assert path_gap(far, alone) < 0.01


def test_a_peer_goal_beside_the_heading_line_bends_the_docking_path(ros_env, probe):
    """
    A peer's goal beside the heading line bends the docking path.

    Robot 1's goal (published like the supervisor's, latched) lies 0.4 m beside robot 0's
    heading line, 2 m behind its goal: robot 0 plans an arc, says so, and drives it.
    """
    probe.record('/robot_0/pose')
    probe.publisher('/robot_1/goal', latched=True).publish(Pose2D(x=6.0, y=0.4, theta=0.0))
    goal_pub = probe.publisher('/robot_0/goal', latched=True)
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0])
    try:
        assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20), 'no pose published'
        goal_pub.publish(GOAL)
        start = len(probe.messages('/robot_0/pose'))
        probe.wait_for(lambda: len(probe.messages('/robot_0/pose')) - start > 6 * 50, 26)
    finally:
        stop(proc)
    log = proc.stdout.read()
    assert 'docking forwards along an arc, k = -0.30 1/m' in log, log
    ys = [m.y for _, m in probe.messages('/robot_0/pose')[start:]]
    assert min(ys) < -0.5          # off the heading line, toward the arc's start on the right


def test_an_agent_group_shares_one_subscription_per_peer_topic(ros_env, probe, tmp_path):
    """
    An agent group subscribes once per topic of the robots outside it.

    Three agents of a team of four in one process: one subscription per topic of the robot
    outside it (robot 3, faked by the probe), none to the group's own poses, and every agent
    hears all three others.
    """
    from std_msgs.msg import Float64MultiArray
    import json
    import subprocess
    import sys
    from formation_control.ros.wire import TELEMETRY
    poses = tmp_path / 'poses.json'
    poses.write_text(json.dumps({'0': [0.0, 0.0, 0.0], '1': [0.0, 2.0, 0.0],
                                 '2': [0.0, 4.0, 0.0]}))
    for i in range(3):
        probe.record(f'/robot_{i}/telemetry', Float64MultiArray)
    fake = probe.publisher('/robot_3/pose')
    proc = subprocess.Popen([sys.executable, '-m', 'formation_control.ros.agent.agent_group',
                             '--robots', '0:3', '--poses', str(poses), '--ros-args',
                             '-p', 'num_robots:=4'], env=ros_env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    heard = TELEMETRY.index('peers_heard')

    def all_hear_three():
        fake.publish(Pose2D(x=6.0, y=0.0, theta=0.0))
        return all(probe.messages(f'/robot_{i}/telemetry') and
                   probe.messages(f'/robot_{i}/telemetry')[-1][1].data[heard] == 3
                   for i in range(3))
    try:
        assert probe.wait_for(all_hear_three, 30), [
            probe.messages(f'/robot_{i}/telemetry')[-1:] for i in range(3)]
        node = probe.node
        assert node.count_subscribers('/robot_3/pose') == 1       # the group's, once
        assert node.count_subscribers('/robot_3/goal') == 1
        for i in range(3):   # only the probe listens to the group's own robots
            assert node.count_subscribers(f'/robot_{i}/telemetry') == 1
            assert node.count_subscribers(f'/robot_{i}/pose') == 0
            assert node.count_subscribers(f'/robot_{i}/goal') == 1  # the agent's own goal
    finally:
        stop(proc)


def test_a_group_on_simulated_time_ticks_with_the_clock_topic(ros_env, probe, tmp_path):
    """
    With use_sim_time:=true the group's timer and dynamics follow /clock, not the wall.

    No tick while /clock is silent, 50 ticks per simulated second while it runs at 2x; the
    telemetry at its own rate of that clock, 25 Hz (every second tick).
    """
    import json
    import subprocess
    import sys
    import time
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64MultiArray
    from formation_control.ros.wire import TELEMETRY
    poses = tmp_path / 'poses.json'
    poses.write_text(json.dumps({'0': [0.0, 0.0, 0.0], '1': [0.0, 5.0, 0.0]}))
    probe.record('/robot_0/telemetry', Float64MultiArray)
    clock = probe.publisher('/clock', Clock)
    proc = subprocess.Popen([sys.executable, '-m', 'formation_control.ros.agent.agent_group',
                             '--robots', '0:2', '--poses', str(poses), '--ros-args',
                             '-p', 'num_robots:=2', '-p', 'use_sim_time:=true',
                             '-p', 'telemetry_rate_hz:=25.0'], env=ros_env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    def tick_clock(seconds, start_ns):
        """Publish /clock in 10 ms steps at twice the wall rate; return the last time."""
        now = start_ns
        for _ in range(int(round(seconds / 0.01))):
            now += 10_000_000
            clock.publish(Clock(clock=Time(sec=now // 10 ** 9, nanosec=now % 10 ** 9)))
            time.sleep(0.005)
        return now
    try:
        probe.wait_for(lambda: probe.node.count_subscribers('/clock') >= 2, 20)
        probe.wait_for(lambda: False, 2.0)
        assert probe.messages('/robot_0/telemetry') == []          # /clock silent: no tick
        probe.publisher('/robot_0/goal', latched=True).publish(Pose2D(x=8.0, y=0.0))
        now = tick_clock(1.0, 10 ** 9)                              # settle on the clock
        first = len(probe.messages('/robot_0/telemetry'))
        wall = time.monotonic()
        now = tick_clock(4.0, now)
        wall = time.monotonic() - wall
        probe.wait_for(lambda: False, 0.5)
        got = probe.messages('/robot_0/telemetry')[first:]
        probe.wait_for(lambda: False, 1.0)                          # /clock silent again
        assert len(probe.messages('/robot_0/telemetry')) == first + len(got)
    finally:
        stop(proc)
    assert 1.5 < wall < 3.5                                     # ~2 s of wall for 4 s of clock
    assert 0.85 * 100 < len(got) < 1.1 * 100, len(got)          # 25 Hz of simulated time
    t = np.array([m.data[0] for _, m in got])
    assert np.diff(t).min() > 0.04 - 1e-6                        # never faster than 25 Hz
    x = np.array([m.data[1] for _, m in got])
    assert 3.5 < t[-1] - t[0] <= 4.0 + 1e-9                     # the law's t is clock time
    stamp = np.array([m.data[TELEMETRY.index('pose_time')] for _, m in got])
    assert 1.0 < stamp[0] and stamp[-1] <= now * 1e-9           # the poses' times on /clock
    assert stamp - t == pytest.approx(np.full(len(t), stamp[0] - t[0]), abs=1e-6)
    assert 0.0 < x[-1] - x[0] <= 2.0 * (t[-1] - t[0]) + 1e-9    # |V| <= c over clock time


def parameter_dump(probe, node_name, timeout=30.0):
    """
    Return what `ros2 param dump` gets from ``node_name``: {name: ParameterValue}.

    list_parameters, then get_parameters of every listed name, through the node's services.
    """
    from rcl_interfaces.srv import GetParameters, ListParameters

    def call(srv, suffix, request):
        client = probe.node.create_client(srv, f'{node_name}/{suffix}')
        assert client.wait_for_service(timeout_sec=timeout), f'no {node_name}/{suffix}'
        future = client.call_async(request)
        assert probe.wait_for(future.done, timeout)
        return future.result()
    names = call(ListParameters, 'list_parameters', ListParameters.Request()).result.names
    values = call(GetParameters, 'get_parameters', GetParameters.Request(names=names)).values
    return dict(zip(names, values)) if len(values) == len(names) else {}


# the parameters rclpy declares on every node
ROS_OWN = {'use_sim_time', 'start_type_description_service'}


def test_ros2_param_dump_of_every_node_returns_every_declared_parameter(ros_env, probe,
                                                                        tmp_path):
    """
    Each node lists exactly its own parameters, every one with a value.

    One unset parameter would empty rclpy's whole get_parameters answer; a node lists only
    the layers it uses (an agent no formation, the supervisor no odometry filter).
    """
    import subprocess
    import sys

    from rcl_interfaces.msg import ParameterType
    from formation_control.core.param_tables import AGENT_TABLE, NODE_LAYERS, SUPERVISOR_TABLE
    sup = subprocess.Popen([sys.executable, '-m', SUPERVISOR_MODULE,
                            '--ros-args', '-p', 'num_robots:=2', '-p', f'out_dir:={tmp_path}'],
                           env=ros_env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0])
    try:
        for node, table in (('/robot_0/agent', NODE_LAYERS['agent'] + AGENT_TABLE),
                            ('/supervisor', NODE_LAYERS['supervisor'] + SUPERVISOR_TABLE)):
            dump = parameter_dump(probe, node)
            assert {p.name for p in table} <= set(dump), node
            assert set(dump) - {p.name for p in table} <= ROS_OWN, node
            unset = [n for n, v in dump.items() if v.type == ParameterType.PARAMETER_NOT_SET]
            assert unset == [], node
            assert dump['initial_poses'].type == ParameterType.PARAMETER_DOUBLE_ARRAY
    finally:
        stop(proc, sup)


def test_a_tick_at_an_instant_already_stepped_steps_nothing(ros_env):
    """
    A starved process may run its timer again before /clock moves: that tick does nothing.

    Stepping the law again at the same instant would ramp its speed with no time passing and
    send a command that the car then drives on until the next tick.
    """
    from rclpy.clock import ClockType
    from rclpy.time import Time
    from formation_control.ros.agent import local_team
    from formation_control.ros.agent.agent_node import AgentNode
    from ros_harness import node_in_test
    sent = []
    with node_in_test(ros_env, AgentNode, num_robots=2, use_sim_time=True) as node:
        team = local_team.start(node, [node])
        team.table.hear_goal(0, (8.0, 0.0, 0.0))
        command = team.plant.command
        team.plant.command = lambda u, now=None: (sent.append(u.copy()), command(u, now))
        for ns in (10 ** 9, 10 ** 9 + 20_000_000, 10 ** 9 + 20_000_000, 10 ** 9 + 40_000_000):
            team.tick(Time(nanoseconds=ns, clock_type=ClockType.ROS_TIME))
    assert len(sent) == 3
