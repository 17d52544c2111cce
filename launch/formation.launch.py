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
Launch the team: ros2 launch formation_control formation.launch.py num_robots:=8.

The supervisor and N agent nodes (one process each, namespace /robot_<i>; with
agents_per_process:=K, agent groups of K nodes per process; with plant:=external also the
world node, which simulates the cars and owns /clock), every node reading the
package's config/formation.yaml (or config:=FILE). The processes are those formation-launch
starts (formation_control.ros.launching.team_layout). The launch ends when the supervisor ends (its
verdict is in its log and in summary.json): the agents then get SIGINT and exit cleanly,
and `ros2 launch` exits with status 1 if the run failed (the supervisor's exit status).
Set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a private ROS_DOMAIN_ID in the shell first
(formation-launch does this for you).
"""
import os

from ament_index_python.packages import get_package_share_directory
from formation_control.arg_parser import waypoints
from formation_control.core import param_tables, params, scenario
from formation_control.ros.launching.team_layout import (agent_units, robot_subset,
                                                         scenario_overrides, START_PREFIX,
                                                         world_mode)
from formation_control.ros.wire import intruder_namespace, robot_namespace
from launch import LaunchDescription
from launch.actions import (DeclareLaunchArgument, EmitEvent, OpaqueFunction,
                            RegisterEventHandler, SetEnvironmentVariable)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

# name: (default, description); "" means: the parameter file's value
ARGUMENTS = {
    'num_robots': ('8', 'number of robots N'),
    'seed': ('0', 'seed of the initial poses (the seeded scenario)'),
    'controller': ('pose', f"control law: one of {', '.join(param_tables.CONTROLLERS)}"),
    'duration': ('60.0', 'run length [s] after the goals go out; the launch ends then'),
    'settle_time': ('0.0', 'end the run once every robot has held its goal this long [s]; '
                           '0: run the whole duration'),
    'rate_hz': ('', "control rate [Hz] (default: the parameter file's, 50)"),
    'out_dir': ('', "the supervisor's run folder (default: "
                    '$ROS_HOME/formation_control/run_<date>_<time>, ROS_HOME ~/.ros)'),
    'config': ('', "YAML parameter file (default: the package's config/formation.yaml)"),
    'agents_per_process': ('1', 'agent nodes per process: 1, or K for agent groups'),
    'robots': ('', 'start only the agents of robots A:B (A included, B excluded) here; '
                   'default: all'),
    'plant': ('internal', 'internal: each agent drives its own bicycle; external: the world '
                          'node simulates the cars behind odom / cmd_vel and owns /clock '
                          '(every node on use_sim_time)'),
    'realtime_factor': ('1.0', 'plant:=external: simulated seconds per wall second'),
    'lockstep': ('false', 'plant:=external: true: the world steps once every robot sent its '
                          'command for the step (a deterministic run)'),
    'world': ('kinematic', 'plant:=external: kinematic: the world node simulates the cars and '
                           "owns /clock; bullet: the same with pybullet's racecar; none: the "
                           'robots of your own drivers (odom out, '
                           'cmd_vel in), every node on wall time unless use_sim_time:=true'),
    'use_sim_time': ('false', 'world:=none: every node on /clock (your simulator publishes '
                              'it)'),
    'map': ('', 'nav2 map YAML of static obstacles (a relative path not found here is looked '
                'up in the package share, e.g. config/maps/pillars.yaml); the supervisor '
                'publishes it on /map'),
    'intruder': ('', 'X0,Y0,HEADING,SPEED[,R]: start an intruder with the supervisor, a robot '
                     'that ignores the team on a line (or a circle); the agents sense it'),
    'formation_path': ('', "X0,Y0;X1,Y1;...: the formation centre's waypoints [m], driven "
                           "in formation, then the team docks; default: the parameter file's"),
    'formation_speed': ('', "the centre's speed along formation_path [m/s] (default: the "
                            "parameter file's, 0.5)"),
    'supervisor': ('true', 'true: start the supervisor here too; false: it runs elsewhere; '
                           'only: start only the supervisor'),
}


def map_file(given):
    """Return the map YAML's absolute path: as given, else in the package share; None: none."""
    if not given:
        return None
    if os.path.isabs(given) or os.path.exists(given):
        return os.path.abspath(given)
    return os.path.join(get_package_share_directory('formation_control'), given)


def team(context):
    arg = {k: LaunchConfiguration(k).perform(context) for k in ARGUMENTS}
    config = arg['config'] or os.path.join(get_package_share_directory('formation_control'),
                                           'config', 'formation.yaml')
    overrides = scenario_overrides(
        num_robots=int(arg['num_robots']), seed=int(arg['seed']),
        controller=arg['controller'], duration=float(arg['duration']),
        settle_time=float(arg['settle_time']),
        rate_hz=float(arg['rate_hz']) if arg['rate_hz'] else None, plant=arg['plant'],
        lockstep=arg['lockstep'] == 'true', map=map_file(arg['map']),
        intruder=[float(v) for v in arg['intruder'].split(',')] if arg['intruder'] else None,
        intruders=1 if arg['intruder'] else None,
        formation_path=waypoints('formation_path:=')(arg['formation_path'])
        if arg['formation_path'] else None,
        formation_speed=float(arg['formation_speed']) if arg['formation_speed'] else None)
    cfg = params.load(config, overrides)
    with_world, sim_time = world_mode(cfg, arg['world'], arg['use_sim_time'] == 'true')
    if sim_time:
        overrides['use_sim_time'] = True
    if arg['supervisor'] not in ('true', 'false', 'only'):
        raise params.ConfigError(f"launch argument supervisor:={arg['supervisor']} is invalid: "
                                 'allowed true, false, only')
    supervisor = Node(package='formation_control', executable='supervisor', name='supervisor',
                      output='screen', prefix=START_PREFIX,
                      parameters=[config, overrides, {'out_dir': arg['out_dir']}])
    nodes = [] if arg['supervisor'] == 'false' else [supervisor]
    if with_world and nodes:    # the world goes with the supervisor
        nodes.append(Node(package='formation_control', executable='world', name='world',
                          output='screen', prefix=START_PREFIX,
                          parameters=[config, overrides,
                                      {'publish_clock': True,
                                       'realtime_factor': float(arg['realtime_factor']),
                                       'engine': 'bullet' if arg['world'] == 'bullet'
                                       else 'kinematic'}]))
    if cfg.intruder and nodes:      # the intruder too
        nodes.append(Node(package='formation_control', executable='intruder', name='intruder',
                          namespace=intruder_namespace(0), output='screen', prefix=START_PREFIX,
                          parameters=[config, overrides]))
    poses = scenario.from_config(cfg)
    robots = robot_subset('robots', arg['robots'], cfg.num_robots)
    units = {} if arg['supervisor'] == 'only' else agent_units(
        cfg.num_robots, int(arg['agents_per_process']), robots)
    for ids in units.values():
        if len(ids) > 1:      # robots A..B-1 in one process, each at its seeded start
            nodes.append(Node(package='formation_control', executable='agent_group',
                              output='screen', prefix=START_PREFIX,
                              arguments=['--robots', f'{ids[0]}:{ids[-1] + 1}'],
                              parameters=[config, overrides]))
            continue
        i = ids[0]
        nodes.append(Node(package='formation_control', executable='agent', name='agent',
                          namespace=robot_namespace(i), output='screen', prefix=START_PREFIX,
                          parameters=[config, overrides,
                                      {'robot_id': i,
                                       'initial_pose': [float(v) for v in poses[i]]}]))
    if arg['supervisor'] == 'false':
        return nodes
    ended = RegisterEventHandler(OnProcessExit(target_action=supervisor,
                                               on_exit=end_with_the_supervisor))
    return nodes + [ended]


class RunFailed(RuntimeError):
    """The supervisor's verdict was a failure: launch reports it and exits with status 1."""


def end_with_the_supervisor(event, context):
    """
    End the launch with the supervisor, and with its verdict.

    Exit status 0 (the run passed, or was stopped on request): a clean shutdown. Any other:
    an exception, which launch logs ("Caught exception in launch ...") before it shuts down
    and makes `ros2 launch` exit with status 1, the one way a launch file has to fail it.
    """
    if event.returncode != 0:
        raise RunFailed(f'the run failed: the supervisor exited with status {event.returncode} '
                        '(its verdict is in its log and in summary.json)')
    return [EmitEvent(event=Shutdown(reason='the supervisor ended the run'))]


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(k, default_value=v, description=d)
         for k, (v, d) in ARGUMENTS.items()]
        + [SetEnvironmentVariable('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST'),
           OpaqueFunction(function=team)])
