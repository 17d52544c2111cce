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
The messaging floor: what one agent process costs with no law, no plant and no records.

N processes, each one node in robot_i's namespace that does only the agent's traffic: at
the control rate it publishes a Pose2D on pose and a Float64MultiArray of the telemetry's
length on telemetry (wire.POSE_QOS), and it subscribes to every other robot's pose, on the
project's executor (spinning.make_executor); one more process listens to every pose and
telemetry topic, as the supervisor does. The figure is the CPU per robot process over the
middle of the run, the same window and /proc counters as launch_bench.py, so it compares
with the agents' CPU measured there (the agent process's CPU against the
reference's).

    python benchmarks/messaging_floor.py                   # N = 8, 50 Hz, 30 s
    python benchmarks/messaging_floor.py --num-robots 16 --rate-hz 10
"""
import argparse
import os
import subprocess
import sys
import time

from formation_control.ros.launching.ros_env import private_domain_env
from formation_control.ros.spinning import make_executor
from formation_control.ros.wire import POSE, POSE_QOS, robot_namespace, robot_topic, TELEMETRY
from formation_control.ros.wire import TELEMETRY_TOPIC
from geometry_msgs.msg import Pose2D
import rclpy
from std_msgs.msg import Float64MultiArray

sys.path.insert(0, os.path.dirname(__file__))
from launch_bench import cpu_seconds  # noqa: E402, I100


def member(i, n, rate_hz, seconds):
    """Robot i's traffic alone (i < n), or the listener of every topic (i == n)."""
    rclpy.init()
    node = rclpy.create_node('floor', namespace=robot_namespace(i) if i < n else '/')
    heard = [0]

    def count(_msg):
        heard[0] += 1
    others = [j for j in range(n) if j != i]
    for j in others:
        node.create_subscription(Pose2D, robot_topic(j, POSE), count, POSE_QOS)
    if i == n:
        for j in others:
            node.create_subscription(Float64MultiArray, robot_topic(j, TELEMETRY_TOPIC), count,
                                     POSE_QOS)
    else:
        pose = node.create_publisher(Pose2D, POSE, POSE_QOS)
        telemetry = node.create_publisher(Float64MultiArray, TELEMETRY_TOPIC, POSE_QOS)

        def tick():
            pose.publish(Pose2D(x=float(i), y=time.time(), theta=0.0))
            telemetry.publish(Float64MultiArray(data=[time.time()] * len(TELEMETRY)))
        node.create_timer(1.0 / rate_hz, tick)
    executor = make_executor()
    executor.add_node(node)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.1)
    print(heard[0], flush=True)
    node.destroy_node()
    rclpy.shutdown()


def measure(n, rate_hz, seconds):
    """Return the mean CPU % per robot process over the middle of a ``seconds`` run."""
    env = private_domain_env()
    procs = [subprocess.Popen([sys.executable, __file__, '--member', str(i),
                               '--num-robots', str(n), '--rate-hz', str(rate_hz),
                               '--duration', str(seconds)], env=env, stdout=subprocess.PIPE,
                              text=True) for i in range(n + 1)]
    time.sleep(0.3 * seconds)
    t0, c0 = time.monotonic(), [cpu_seconds(p.pid) for p in procs[:n]]
    time.sleep(0.4 * seconds)
    t1, c1 = time.monotonic(), [cpu_seconds(p.pid) for p in procs[:n]]
    heard = [int(p.communicate()[0].split()[-1]) for p in procs]
    expected = (n - 1) * rate_hz * seconds
    cpu = [100.0 * (b - a) / (t1 - t0) for a, b in zip(c0, c1)]
    return sum(cpu) / n, min(heard[:n]) / expected


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument('--num-robots', type=int, default=8)
    p.add_argument('--rate-hz', type=float, default=50.0)
    p.add_argument('--duration', type=float, default=30.0)
    p.add_argument('--member', type=int, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.member is not None:
        member(args.member, args.num_robots, args.rate_hz, args.duration)
        return
    cpu, heard = measure(args.num_robots, args.rate_hz, args.duration)
    print(f'messaging floor, N = {args.num_robots}, {args.rate_hz:g} Hz: CPU per robot '
          f'process {cpu:.1f} %; poses heard {100 * heard:.0f} % of those sent (the least)')


if __name__ == '__main__':
    main()
