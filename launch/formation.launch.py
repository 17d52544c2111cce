"""ros2 launch formation_control formation.launch.py num_robots:=8 seed:=0 controller:=pose

N agent nodes (one process each, namespace /robot_<i>; with agents_per_process:=K, agent
groups of K nodes per process) and the supervisor, every node reading the package's
config/formation.yaml. Set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
and a private ROS_DOMAIN_ID in the shell first (formation-launch does this for you).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction, SetEnvironmentVariable
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from formation_control import params, scenario

ARGUMENTS = {"num_robots": "8", "seed": "0", "controller": "pose", "duration": "60.0",
             "out_dir": "formation_run", "config": "", "agents_per_process": "1"}


def team(context):
    arg = {k: LaunchConfiguration(k).perform(context) for k in ARGUMENTS}
    config = arg["config"] or os.path.join(get_package_share_directory("formation_control"),
                                           "config", "formation.yaml")
    cfg = params.load(config, {"num_robots": int(arg["num_robots"]), "seed": int(arg["seed"]),
                               "controller": arg["controller"],
                               "duration": float(arg["duration"])})
    overrides = {"num_robots": cfg.num_robots, "seed": cfg.seed, "controller": cfg.controller,
                 "duration": cfg.duration}
    nodes = [Node(package="formation_control", executable="supervisor", name="supervisor",
                  output="screen", parameters=[config, overrides, {"out_dir": arg["out_dir"]}])]
    per_process = int(arg["agents_per_process"])
    if per_process > 1:      # robots A..B-1 in one process, each at its seeded start
        for a in range(0, cfg.num_robots, per_process):
            b = min(a + per_process, cfg.num_robots)
            nodes.append(Node(package="formation_control", executable="agent_group",
                              output="screen", arguments=["--robots", f"{a}:{b}"],
                              parameters=[config, overrides]))
        return nodes
    for i, pose in enumerate(scenario.from_config(cfg)):
        nodes.append(Node(package="formation_control", executable="agent", name="agent",
                          namespace=f"robot_{i}", output="screen",
                          parameters=[config, overrides, {"robot_id": i,
                                                          "initial_pose": [float(v) for v in pose]}]))
    return nodes


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v) for k, v in ARGUMENTS.items()]
        + [SetEnvironmentVariable("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"),
           OpaqueFunction(function=team)])
