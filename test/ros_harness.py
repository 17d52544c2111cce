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

"""Test-side ROS: a probe node in a test's own domain, and agent processes to talk to."""
import contextlib
import subprocess
import sys
import threading
import time

from formation_control.ros.wire import GOAL_QOS, POSE_QOS
from geometry_msgs.msg import Pose2D
import rclpy
from rclpy.executors import SingleThreadedExecutor


class Probe:
    """A node of the test's own, spinning in a thread, in the domain of ``env``."""

    def __init__(self, env):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(env['ROS_DOMAIN_ID']))
        self.node = rclpy.create_node('probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.lock = threading.Lock()
        self.received = {}
        self.publishers = {}
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # the context is shut down under us at the end
                return

    def record(self, topic, msg_type=Pose2D, qos=POSE_QOS):
        """Keep (monotonic time, message) of everything heard on ``topic`` from now on."""
        with self.lock:
            known = topic in self.received
            self.received[topic] = []
        if known:
            return

        def keep(msg):
            with self.lock:
                self.received[topic].append((time.monotonic(), msg))
        self.node.create_subscription(msg_type, topic, keep, qos)

    def messages(self, topic):
        with self.lock:
            return list(self.received[topic])

    def publisher(self, topic, msg_type=Pose2D, latched=False):
        key = (topic, msg_type, latched)
        if key not in self.publishers:
            self.publishers[key] = self.node.create_publisher(msg_type, topic,
                                                              GOAL_QOS if latched else POSE_QOS)
        return self.publishers[key]

    def wait_for(self, predicate, timeout):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            time.sleep(0.05)
        return False

    def close(self):
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=2.0)


@contextlib.contextmanager
def node_in_test(env, node_class, **parameters):
    """
    Yield a ``node_class`` node built in this process, in the domain of ``env``; no spinning.

    ``parameters`` are its overrides. The node and its context end with the block.
    """
    from rclpy.parameter import Parameter
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env['ROS_DOMAIN_ID']))
    try:
        node = node_class(context=context, parameter_overrides=[
            Parameter(name, value=value) for name, value in parameters.items()])
        try:
            yield node
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def agent(env, robot_id, num_robots, initial_pose, **extra):
    """Start an agent process, /robot_<id>, with parameters as -p overrides."""
    args = [sys.executable, '-m', 'formation_control.ros.agent.agent_node', '--ros-args',
            '-r', f'__ns:=/robot_{robot_id}', '-p', f'robot_id:={robot_id}',
            '-p', f'num_robots:={num_robots}',
            '-p', 'initial_pose:=[' + ','.join(str(float(v)) for v in initial_pose) + ']']
    for name, value in extra.items():
        args += ['-p', f'{name}:={value}']
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def stop(*procs):
    for p in procs:
        if p.poll() is None:
            p.send_signal(2)
    for p in procs:
        try:
            p.wait(5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def processes_in_domain(domain):
    """{pid: (argv, environment)} of every process on this machine in ROS_DOMAIN_ID ``domain``."""
    import os
    found = {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/environ', 'rb') as fh:
                env = dict(kv.split(b'=', 1) for kv in fh.read().split(b'\0') if b'=' in kv)
            with open(f'/proc/{entry}/cmdline', 'rb') as fh:
                argv = [a.decode() for a in fh.read().split(b'\0') if a]
        except OSError:
            continue
        ours = 'formation_control' in ' '.join(argv)
        if ours and env.get(b'ROS_DOMAIN_ID') == str(domain).encode():
            found[int(entry)] = (argv, {k.decode(): v.decode() for k, v in env.items()})
    return found
