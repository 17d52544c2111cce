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
What every executable shares on the command line.

Argument errors as one line, and the ROS nodes' ``--help``, answered before any ROS work
(no node, no file, no rclpy import). The console scripts ``formation-agent`` / ``agent``
and ``formation-supervisor`` / ``supervisor`` enter here; the node itself is imported only
to run it.

The stop handler goes in before anything else this module does: from its first statement
on, a Ctrl-C or SIGTERM is a request the process ends on cleanly (records written, exit 0),
whatever it is doing (importing numpy or rclpy, building its nodes). Only Python's own
start-up and the package's two empty ``__init__`` modules come before it.
"""
from .stop_request import STOP

STOP.install()

import argparse  # noqa: E402, I100
import importlib  # noqa: E402
import sys  # noqa: E402

from ..arg_parser import OneLineParser  # noqa: E402

ROS_ARGS = '--ros-args'
ROS_EPILOG = """ROS arguments (after --ros-args), as for any ROS 2 node:
  -p NAME:=VALUE          set a parameter (every parameter, its default and its range:
                          config/formation.yaml, or `ros2 param describe` on a running node)
  --params-file FILE      a YAML parameter file, e.g. config/formation.yaml
  -r __ns:=/robot_<i>     the node's namespace (an agent: its robot's topics)
  -r __node:=NAME         the node's name"""

AGENT_USAGE = """One robot's agent node: it integrates its own bicycle model, runs its local
control law on the neighbours it senses within the sensing radius, and publishes its pose
on <ns>/pose and its telemetry on <ns>/telemetry; it takes its goal from <ns>/goal.

  ros2 run formation_control agent --ros-args -r __ns:=/robot_3 -p robot_id:=3 \\
      --params-file config/formation.yaml        # or: formation-agent --ros-args ..."""

SUPERVISOR_USAGE = """The supervisor node: publishes each robot's goal (the formation, latched),
records the run (distances.csv, goal_errors.csv, bag/, status.json, summary.json, figures
in out_dir) and reports convergence, separation, collisions and lost robots. The formation
parameters are dynamic: `ros2 param set /supervisor formation line` re-forms the team.

  ros2 run formation_control supervisor --ros-args -p out_dir:=run_out \\
      --params-file config/formation.yaml        # or: formation-supervisor --ros-args ..."""

WORLD_USAGE = """The world node: every car of the team for agents with plant:=external. Each car
is the project's bicycle driven by the TwistStamped on /robot_<i>/cmd_vel and reporting
nav_msgs/Odometry on /robot_<i>/odom; with publish_clock:=true it owns the time and
publishes /clock (then run the agents and the supervisor with use_sim_time:=true).

  ros2 run formation_control world --ros-args -p publish_clock:=true \\
      --params-file config/formation.yaml        # or: formation-world --ros-args ..."""

INTRUDER_USAGE = """A robot that ignores the team: it drives a straight line (or a circle) at a
given speed and publishes its Pose2D on <ns>/pose; agents with intruders:=1 sense
/intruder_0/pose within R like a neighbour that never yields. Its time starts with robot
0's goal (start_on_goal).

  ros2 run formation_control intruder --ros-args -r __ns:=/intruder_0 \\
      -p "intruder:=[-10.0, 0.0, 0.0, 1.0]"      # or: formation-intruder --ros-args ..."""


AGENT_GROUP_USAGE = """Several agent nodes in one process, on one executor, stepped together
(one law evaluation per tick for all of them): each still its own node /robot_<i>/agent
with its own topics. One process is one DDS participant, so a team larger than LOCALHOST
discovery's ~30 processes fits. Without --poses, each robot starts at its pose in the
seeded scenario.

  ros2 run formation_control agent_group --robots 0:16 --ros-args \\
      --params-file config/formation.yaml     # or: formation-agent-group --robots 0:16 ..."""


def split_ros_args(argv):
    """Split ``argv`` into the program's own arguments and the ROS ones (from --ros-args on)."""
    if ROS_ARGS in argv:
        k = argv.index(ROS_ARGS)
        return argv[:k], argv[k:]
    return list(argv), []


def node_parser(program, usage):
    return OneLineParser(prog=program, description=usage, epilog=ROS_EPILOG,
                         formatter_class=argparse.RawDescriptionHelpFormatter)


def _node_main(program, usage, module, argv):
    argv = sys.argv[1:] if argv is None else argv
    options, ros = split_ros_args(argv)
    node_parser(program, usage).parse_args(options)        # --help exits here
    return importlib.import_module(f'formation_control.ros.{module}').main([program, *ros])


def agent_group(argv=None):
    """``--robots A:B [--poses FILE] [--ros-args ...]``: the agents of robots A..B-1."""
    from ..core.params import ConfigError, parse_range, read_pose_file
    argv = sys.argv[1:] if argv is None else argv
    options, ros = split_ros_args(argv)
    p = node_parser('formation-agent-group', AGENT_GROUP_USAGE)
    p.add_argument('--robots', required=True, help='ids A:B (A included, B excluded)')
    p.add_argument('--poses', help='JSON file {id: [x, y, theta]} of initial poses '
                                   "(default: the seeded scenario's)")
    args = p.parse_args(options)
    try:
        robots = parse_range('--robots', args.robots)
        poses = read_pose_file(args.poses) if args.poses else {}
    except ConfigError as exc:
        p.exit(2, f'{p.prog}: error: {exc}\n')
    group = importlib.import_module('formation_control.ros.agent.agent_group')
    return group.main(robots, poses, [p.prog, *ros])


def agent(argv=None):
    return _node_main('formation-agent', AGENT_USAGE, 'agent.agent_node', argv)


def supervisor(argv=None):
    return _node_main('formation-supervisor', SUPERVISOR_USAGE, 'supervisor.supervisor_node', argv)


def world(argv=None):
    return _node_main('formation-world', WORLD_USAGE, 'world_node', argv)


def intruder(argv=None):
    return _node_main('formation-intruder', INTRUDER_USAGE, 'intruder_node', argv)
