"""Several agent nodes in one process, on one executor: each still its own node, namespace
and topics (/robot_<i>/...). One process is one DDS participant, so a team larger than
LOCALHOST discovery's ~32 processes fits (SPEC S7). The agents are stepped together
(local_team: one law call per tick for all of them) and share one peer table, fed by one
subscription per topic of the robots in other processes (node /agent_group_<A>/peers); the
group's own robots hand their poses to it directly, as an intra-process channel would.

    ros2 run formation_control agent_group --robots 0:16 --ros-args \
        --params-file config/formation.yaml     # or: formation-agent-group --robots 0:16 ...

Without --poses, each robot starts at its pose in the seeded scenario (S5), as an agent
node without initial_pose does.
"""
import argparse
import json
import sys

from rclpy.node import Node
from rclpy.parameter import Parameter

from . import local_team
from .agent_node import AgentNode
from .params import ConfigError, parse_range
from .ros_params import exit_on_config_error
from .spinning import run

PROGRAM = "formation-agent-group"


def parse(argv):
    p = argparse.ArgumentParser(prog=PROGRAM, description=__doc__)
    p.add_argument("--robots", required=True, help="ids A:B (A included, B excluded)")
    p.add_argument("--poses", help="JSON file {id: [x, y, theta]} of initial poses "
                                   "(default: the seeded scenario's)")
    return p.parse_args(argv)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ros_args = argv[argv.index("--ros-args"):] if "--ros-args" in argv else []
    args = parse(argv[:len(argv) - len(ros_args)])
    try:
        robots = parse_range("--robots", args.robots)
    except ConfigError as exc:
        exit_on_config_error(PROGRAM, exc)
    poses = {}
    if args.poses:
        with open(args.poses, encoding="utf-8") as fh:
            poses = json.load(fh)

    def make():
        agents = [AgentNode(namespace=f"/robot_{i}", parameter_overrides=[
            Parameter("robot_id", value=i),
            *([Parameter("initial_pose", value=[float(v) for v in poses[str(i)]])]
              if str(i) in poses else [])])
            for i in robots]
        feed = Node("peers", namespace=f"/agent_group_{robots[0]}")
        feed.team = local_team.start(feed, agents)
        return [feed] + agents

    run(PROGRAM, make, [PROGRAM, *ros_args])


if __name__ == "__main__":
    main()
