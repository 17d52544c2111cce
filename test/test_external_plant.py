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

"""An agent driving a robot it does not simulate: odometry in, TwistStamped out (math S1.1)."""
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray
from formation_control.core.twist import quaternion_from_yaw
from formation_control.ros import health
from formation_control.ros.wire import DIAGNOSTICS, DIAGNOSTICS_QOS, DRIVE_QOS
from geometry_msgs.msg import Pose2D, TwistStamped
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from ros_harness import agent, node_in_test, Probe, stop

pytestmark = pytest.mark.ros     # real ROS 2 processes


@pytest.fixture
def probe(ros_env):
    p = Probe(ros_env)
    yield p
    p.close()


def odometry(x, y, yaw):
    msg = Odometry()
    msg.header.frame_id = 'odom'
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    _, _, qz, qw = quaternion_from_yaw(yaw)
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = float(qz), float(qw)
    return msg


def test_odometry_in_commands_out_and_a_silent_odometry_stops_the_robot(ros_env, probe):
    probe.record('/robot_0/pose')
    probe.record('/robot_0/cmd_vel', TwistStamped, DRIVE_QOS)
    odom = probe.node.create_publisher(Odometry, '/robot_0/odom', DRIVE_QOS)
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0], plant='external')
    try:
        assert probe.wait_for(lambda: probe.messages('/robot_0/cmd_vel'), 20), 'no command'
        assert probe.messages('/robot_0/pose') == []         # no odometry: no pose to report
        probe.publisher('/robot_0/goal', latched=True).publish(Pose2D(x=8.0, y=0.0, theta=0.0))
        x = 0.0

        def driving():
            odom.publish(odometry(x, 1.0, 0.2))
            moving = [m for _, m in probe.messages('/robot_0/cmd_vel') if m.twist.linear.x]
            return len(moving) > 20
        assert probe.wait_for(driving, 20), 'no velocity command after odometry and a goal'
        pose = probe.messages('/robot_0/pose')[-1][1]
        assert (pose.x, pose.y, round(pose.theta, 12)) == (0.0, 1.0, 0.2)
        cmd = [m for _, m in probe.messages('/robot_0/cmd_vel')][-1]
        assert abs(cmd.twist.linear.x) <= 2.0 and cmd.header.frame_id == 'base_link'
        # |w_z| = |V tan(phi)| / d with |phi| <= max_steering = 0.55
        assert abs(cmd.twist.angular.z) <= abs(cmd.twist.linear.x) * np.tan(0.55) + 1e-12
        probe.wait_for(lambda: False, 1.5)                   # odometry silent for 1.5 s
        silent = probe.messages('/robot_0/cmd_vel')[-10:]
        assert all(m.twist.linear.x == 0.0 and m.twist.angular.z == 0.0 for _, m in silent)
        poses = len(probe.messages('/robot_0/pose'))
        probe.wait_for(lambda: False, 0.3)
        assert len(probe.messages('/robot_0/pose')) == poses  # no pose while silent
        x = 0.5
        assert probe.wait_for(driving, 10)
        assert probe.wait_for(lambda: probe.messages('/robot_0/pose')[-1][1].x == 0.5, 5)
    finally:
        stop(proc)
    log = proc.stdout.read()
    assert log.count('no odometry for 0.5 s (odom_timeout): commanding zero velocity') == 1
    assert log.count('odometry received: driving') == 2


def world_process(env):
    return subprocess.Popen(
        [sys.executable, '-m', 'formation_control.ros.world_node', '--ros-args',
         '-p', 'num_robots:=2', '-p', 'publish_clock:=true', '-p', 'realtime_factor:=2.0'],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


@pytest.mark.parametrize('world_first', [True, False])
def test_the_world_node_on_its_clock_drives_an_external_agent_to_its_goal(ros_env, probe,
                                                                          world_first):
    """Either start order works; every command obeys |V| <= c and the steering limit."""
    probe.record('/robot_0/pose')
    probe.record('/robot_0/cmd_vel', TwistStamped, DRIVE_QOS)
    procs = []
    try:
        for start in ([world_process, None] if world_first else [None, world_process]):
            procs.append(start(ros_env) if start else agent(
                ros_env, 0, 2, [0.0, 0.0, 0.0], plant='external', use_sim_time='true'))
            probe.wait_for(lambda: False, 2.0)
        assert probe.wait_for(lambda: probe.messages('/robot_0/pose'), 20), 'no pose'
        probe.publisher('/robot_0/goal', latched=True).publish(Pose2D(x=8.0, y=0.0, theta=0.0))

        def docked():
            p = probe.messages('/robot_0/pose')[-1][1]
            return np.hypot(p.x - 8.0, p.y) < 0.02 and abs(p.theta) < np.radians(1.0)
        assert probe.wait_for(docked, 40), probe.messages('/robot_0/pose')[-1][1]
    finally:
        stop(*procs)
    world = procs[0] if world_first else procs[1]
    assert world.returncode == 0, world.stdout.read()
    commands = [m.twist for _, m in probe.messages('/robot_0/cmd_vel')]
    assert len(commands) > 100 and any(c.linear.x for c in commands)
    assert all(abs(c.linear.x) <= 2.0 for c in commands)
    assert all(abs(c.angular.z) <= abs(c.linear.x) * np.tan(0.55) + 1e-12 for c in commands)


def levels(probe, name):
    """Return the levels [(level, message)] heard on /diagnostics for status ``name``."""
    return [(s.level[0] if isinstance(s.level, bytes) else s.level, s.message)
            for _, m in probe.messages(DIAGNOSTICS) for s in m.status if s.name == name]


def test_an_agent_without_odometry_reports_an_error_on_diagnostics(ros_env, probe):
    """No odometry at all: ERROR ('no odometry within odom_timeout'); with it: not ERROR."""
    probe.record(DIAGNOSTICS, DiagnosticArray, DIAGNOSTICS_QOS)
    odom = probe.node.create_publisher(Odometry, '/robot_0/odom', DRIVE_QOS)
    proc = agent(ros_env, 0, 2, [0.0, 0.0, 0.0], plant='external')
    name = 'formation_control: robot_0'
    try:
        assert probe.wait_for(lambda: levels(probe, name), 30), 'no /diagnostics'
        level, message = levels(probe, name)[0]
        assert level == health.ERROR and 'no odometry within odom_timeout' in message
        (status,) = [s for _, m in probe.messages(DIAGNOSTICS) for s in m.status][:1]
        assert status.hardware_id == '/robot_0'
        assert {v.key for v in status.values} >= {'control rate [Hz]', 'odometry age [s]',
                                                  'peers heard', 'mode', 'safety filter cuts'}
        heard = len(levels(probe, name))

        def fed():
            odom.publish(odometry(0.0, 0.0, 0.0))
            return len(levels(probe, name)) > heard + 1
        assert probe.wait_for(fed, 30)
        assert levels(probe, name)[-1][0] != health.ERROR
    finally:
        stop(proc)


def test_in_lockstep_the_world_takes_each_robots_command_for_this_step_once(ros_env):
    """A command stamped with another step (late, early) or a second one is not taken."""
    from rclpy.duration import Duration
    from formation_control.ros.world_node import WorldNode
    with node_in_test(ros_env, WorldNode, num_robots=3, plant='external',
                      lockstep=True) as node:

        def command(i, v, stamp):
            msg = TwistStamped()
            msg.header.stamp = stamp.to_msg()
            msg.twist.linear.x = v
            node.on_command(i, msg)
        now, period = node.sim_time, Duration(nanoseconds=20_000_000)
        command(0, 1.0, now)
        command(0, 2.0, now)                       # a repeat
        command(1, 1.0, now + period)              # the next step's
        command(2, 1.0, now + period + period)     # a later step's
        pending = [[v for _, v, _ in queue] for queue in node.world.commands.pending]
        answered = node.answered.tolist()
    assert answered == [True, False, False] and pending == [[1.0], [], []]
