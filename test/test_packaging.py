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
The ament_python layout, and what a ROS user runs.

A real `colcon build` installs what `ros2 run` and `ros2 launch` look for, and the
installed executables run. The launch file builds N + 1 nodes.
"""
import ast
import os
from pathlib import Path
import re
import shlex
import shutil
import subprocess
import sys
import types
import xml.etree.ElementTree as ET

import executables
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_FILES = ('package.xml', 'setup.py', 'setup.cfg', 'resource', 'formation_control',
                 'bin', 'config', 'launch', 'README.md')


def test_package_xml_is_format_3_ament_python():
    root = ET.parse(ROOT / 'package.xml').getroot()
    assert root.get('format') == '3'
    assert root.findtext('name') == 'formation_control'
    assert root.find('export/build_type').text == 'ament_python'
    deps = {e.text for e in root.findall('exec_depend')}
    assert {'rclpy', 'geometry_msgs', 'std_msgs', 'visualization_msgs'} <= deps
    assert (ROOT / 'resource' / 'formation_control').exists()
    cfg = (ROOT / 'setup.cfg').read_text()
    assert 'script_dir=$base/lib/formation_control' in cfg
    assert 'install_scripts=$base/lib/formation_control' in cfg


# the rosdep key of each top-level module the code imports (the standard library has none)
ROSDEP_KEY = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy',
              'matplotlib': 'python3-matplotlib', 'yaml': 'python3-yaml',
              'rosbags': 'python3-rosbags-pip', 'hypothesis': 'python3-hypothesis',
              'pytest': 'python3-pytest', 'mcap': 'python3-mcap-pip',
              'mcap_ros2': 'python3-mcap-ros2-support-pip', 'PIL': 'python3-pil',
              'ompl': 'python3-ompl-pip', 'pydocstyle': 'python3-pydocstyle',
              'shapely': 'python3-shapely', 'pybullet': 'python3-pybullet-pip',
              'pybullet_data': 'python3-pybullet-pip'}
OWN_MODULES = {'formation_control', 'ros_harness', 'run_folder', 'lint_settings', 'netns',
               'executables'}


def imported_modules(folders):
    """Return the top-level modules ``folders`` import, minus the standard library and ours."""
    found = set()
    for folder in folders:
        for path in (ROOT / folder).rglob('*.py'):
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    found |= {a.name.split('.')[0] for a in node.names}
                elif isinstance(node, ast.ImportFrom) and node.level == 0:
                    found.add(node.module.split('.')[0])
    return found - set(sys.stdlib_module_names) - OWN_MODULES


def declared(tag):
    return {e.text for e in ET.parse(ROOT / 'package.xml').getroot().findall(tag)}


def test_package_xml_declares_exactly_what_the_code_imports():
    """
    package.xml declares exactly what the code imports.

    exec_depend: what formation_control/ and launch/ import; test_depend: what test/ imports
    besides; no key that nothing imports.
    """
    run = {ROSDEP_KEY.get(m, m) for m in imported_modules(['formation_control', 'launch'])}
    tests = {ROSDEP_KEY.get(m, m) for m in imported_modules(['test'])} - run
    assert declared('exec_depend') == run
    assert declared('test_depend') == tests


@pytest.mark.parametrize('module, function', [
    ('formation_control.sim.cli', 'main'), ('formation_control.ros.entry_points', 'agent'),
    ('formation_control.ros.launching.launcher', 'main')])
def test_help_loads_no_heavy_library(module, function):
    """--help imports neither scipy, matplotlib, rosbags nor rclpy: it answers at once."""
    probe = (f'import sys\nfrom {module} import {function}\ntry:\n    {function}(["--help"])\n'
             'except SystemExit:\n    pass\n'
             'print(sorted(m for m in ("scipy", "matplotlib", "rosbags", "rclpy") '
             'if m in sys.modules))')
    r = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[-1] == '[]', r.stdout


@pytest.mark.parametrize('command', ['formation-agent', 'formation-agent-group',
                                     'formation-supervisor', 'formation-sim',
                                     'formation-launch'])
def test_every_executable_answers_help_without_starting_anything(tmp_path, ros_env, command):
    """--help prints the usage and exits 0; no node is started and no file is made."""
    r = subprocess.run([executables.command(command), '--help'], cwd=tmp_path, env=ros_env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f'usage: {command}')
    assert command in ('formation-sim', 'formation-launch') or '--ros-args' in r.stdout
    assert r.stderr == ''
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope='module')
def colcon_install(tmp_path_factory):
    colcon = shutil.which('colcon')
    assert colcon, 'colcon is not installed (pip install colcon-common-extensions)'
    ws = tmp_path_factory.mktemp('ws')
    src = ws / 'src' / 'formation_control'
    src.mkdir(parents=True)
    for name in PACKAGE_FILES:
        (shutil.copytree if (ROOT / name).is_dir() else shutil.copy2)(
            ROOT / name, src / name, **({'ignore': shutil.ignore_patterns('__pycache__')}
                                        if (ROOT / name).is_dir() else {}))
    r = subprocess.run([colcon, 'build', '--base-paths', 'src'], cwd=ws, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return ws / 'install' / 'formation_control'


@pytest.mark.ros
def test_colcon_installs_executables_launch_config_and_marker(colcon_install):
    lib = colcon_install / 'lib' / 'formation_control'
    for exe in ('agent', 'agent_group', 'supervisor', 'formation-sim', 'formation-launch'):
        assert os.access(lib / exe, os.X_OK), exe
    share = colcon_install / 'share'
    assert (share / 'ament_index' / 'resource_index' / 'packages' / 'formation_control').exists()
    assert (share / 'formation_control' / 'package.xml').exists()
    assert (share / 'formation_control' / 'launch' / 'formation.launch.py').exists()
    assert (share / 'formation_control' / 'config' / 'formation.yaml').exists()


def imports_after_start_up(argv, env):
    """Return the modules ``argv`` (a Python program) imports beyond Python's own start-up."""
    def imported(cmd):
        r = subprocess.run([sys.executable, '-X', 'importtime', *cmd], env=env,
                           capture_output=True, text=True, timeout=60)
        return [line.split('|')[-1].strip() for line in r.stderr.splitlines()
                if line.startswith('import time:') and not line.endswith('package')]
    own = set(imported(['-c', 'pass']))
    return [m for m in imported(argv) if m not in own]


@pytest.mark.ros
@pytest.mark.parametrize('exe', ['agent', 'agent_group', 'supervisor', 'world', 'intruder'])
def test_installed_executables_enter_the_package_first(colcon_install, ros_env, exe):
    """
    lib/formation_control/<exe> imports formation_control before anything else.

    A generated console-script wrapper first looks its entry point up (importlib.metadata),
    a window in which a Ctrl-C is a KeyboardInterrupt traceback; the package's first module,
    ros.entry_points, makes any stop from then on a clean one.
    """
    site = next((colcon_install / 'lib').glob('python3*/site-packages'))
    env = {**ros_env, 'PYTHONPATH': f"{site}{os.pathsep}{ros_env.get('PYTHONPATH', '')}"}
    imported = imports_after_start_up(
        [str(colcon_install / 'lib' / 'formation_control' / exe), '--help'], env)
    # importtime lists a module once its own imports are done: signal, then stop_request
    assert imported[:4] == ['formation_control', 'formation_control.ros', 'signal',
                            'formation_control.ros.stop_request'], imported[:8]


@pytest.mark.ros
@pytest.mark.parametrize('exe, args, needle', [
    ('agent', ['--ros-args', '-p', 'robot_id:=8'], 'robot_id'),
    ('agent_group', ['--robots', '0:9', '--ros-args', '-p', 'num_robots:=8'], 'robot_id'),
    ('supervisor', ['--ros-args', '-p', 'num_robots:=1'], 'num_robots'),
])
def test_installed_executables_run_as_ros2_run_would(colcon_install, ros_env, exe, args, needle):
    """`ros2 run formation_control <exe>` executes lib/formation_control/<exe>."""
    site = next((colcon_install / 'lib').glob('python3*/site-packages'))
    env = {**ros_env, 'PYTHONPATH': f"{site}{os.pathsep}{ros_env.get('PYTHONPATH', '')}",
           'AMENT_PREFIX_PATH': str(colcon_install)}
    r = subprocess.run([str(colcon_install / 'lib' / 'formation_control' / exe), *args],
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr


@pytest.mark.ros
@pytest.mark.parametrize('override, needle', [
    ('formation_poses:=[1,2,3]', 'ROS reads [1, 2, 3] as integers, write [1.0, 2.0, 3.0]'),
    ('duration:=60', 'ROS reads 60 as an integer, write 60.0')])
def test_an_integer_for_a_double_says_how_to_write_it(tmp_path, ros_env, override, needle):
    r = subprocess.run([executables.command('formation-supervisor'), '--ros-args', '-p',
                        override, '-p', f'out_dir:={tmp_path}'], env=ros_env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], r.stderr


def test_the_parameter_file_is_the_tables():
    """config/formation.yaml is what scripts/parameter_file.py writes from the tables."""
    r = subprocess.run([sys.executable, str(ROOT / 'scripts' / 'parameter_file.py'), '--check'],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def test_the_parameter_file_names_every_parameter_of_every_node():
    """Each node's every declared parameter, with its range; the team's as values."""
    from formation_control.core import param_tables as tables
    text = (ROOT / 'config' / 'formation.yaml').read_text()
    tables = (tables.TABLE, tables.AGENT_TABLE, tables.SUPERVISOR_TABLE, tables.WORLD_TABLE,
              tables.INTRUDER_TABLE)
    for p in (p for table in tables for p in table):
        assert re.search(rf'^[# ]*{p.name}: ', text, re.M), p.name
    values = yaml.safe_load(text)['/**']['ros__parameters']
    assert values == {p.name: p.default for p in tables[0] if p.kind is not list or p.default}
    assert 'allowed an integer >= 2 and <= 10000' in text       # num_robots' range


def _stand_in_launch_modules():
    """Minimal stand-ins for launch / launch_ros (not on PyPI) that record what is built."""
    class Action:
        def __init__(self, *args, **kwargs):
            self.args, self.kwargs = args, kwargs

    class LaunchConfiguration:
        def __init__(self, name):
            self.name = name

        def perform(self, context):
            return context[self.name]
    mods = {
        'launch': types.SimpleNamespace(LaunchDescription=lambda actions: actions),
        'launch.actions': types.SimpleNamespace(
            DeclareLaunchArgument=Action, OpaqueFunction=Action, SetEnvironmentVariable=Action,
            EmitEvent=Action, RegisterEventHandler=Action),
        'launch.event_handlers': types.SimpleNamespace(OnProcessExit=Action),
        'launch.events': types.SimpleNamespace(Shutdown=Action),
        'launch.substitutions': types.SimpleNamespace(LaunchConfiguration=LaunchConfiguration),
        'launch_ros': types.SimpleNamespace(),
        'launch_ros.actions': types.SimpleNamespace(Node=Action),
    }
    return mods


def launch_nodes(monkeypatch, **args):
    """
    Return the nodes formation.launch.py builds for launch arguments ``args``.

    And its actions: the launch arguments, the environment, the team and the event handlers
    it returns.
    """
    for name, mod in _stand_in_launch_modules().items():
        monkeypatch.setitem(sys.modules, name, mod)
    import ament_index_python.packages
    monkeypatch.setattr(ament_index_python.packages, 'get_package_share_directory',
                        lambda pkg: str(ROOT))
    namespace = {}
    exec(compile((ROOT / 'launch' / 'formation.launch.py').read_text(), 'formation.launch.py',
                 'exec'), namespace)
    actions = namespace['generate_launch_description']()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in actions
                if 'default_value' in a.kwargs}
    opaque = [a for a in actions if 'function' in a.kwargs][0]
    built = opaque.kwargs['function']({**defaults, **args})
    return [a for a in built if 'package' in a.kwargs], actions + built


def test_launch_file_spawns_n_agents_and_the_supervisor(monkeypatch):
    nodes, actions = launch_nodes(monkeypatch, num_robots='5')
    assert len(nodes) == 6
    assert nodes[0].kwargs['executable'] == 'supervisor'
    agents = nodes[1:]
    assert [n.kwargs['namespace'] for n in agents] == [f'/robot_{i}' for i in range(5)]
    assert all(n.kwargs['executable'] == 'agent' for n in agents)
    assert [n.kwargs['parameters'][2]['robot_id'] for n in agents] == list(range(5))
    assert all(n.kwargs['parameters'][1]['num_robots'] == 5 for n in nodes)
    assert any(a.args == ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST') for a in actions)


def test_launch_file_describes_every_argument_and_ends_with_the_supervisor(monkeypatch):
    nodes, actions = launch_nodes(monkeypatch, num_robots='3')
    declared = [a for a in actions if 'default_value' in a.kwargs]
    assert len(declared) >= 8 and all(a.kwargs.get('description') for a in declared)
    handlers = [a.args[0] for a in actions if a.args and hasattr(a.args[0], 'kwargs')
                and 'target_action' in a.args[0].kwargs]
    assert len(handlers) == 1 and handlers[0].kwargs['target_action'] is nodes[0]
    assert nodes[0].kwargs['parameters'][2] == {'out_dir': ''}    # the supervisor's default


def test_the_launch_file_starts_every_node_with_the_stop_signals_ignored(monkeypatch):
    """Every node (supervisor, world, intruder, agents, groups) through START_PREFIX."""
    from formation_control.ros.launching.team_layout import START_PREFIX
    for args in ({'num_robots': '3'}, {'num_robots': '4', 'agents_per_process': '2',
                                       'plant': 'external', 'intruder': '-10,0,0,1'}):
        nodes, _ = launch_nodes(monkeypatch, **args)
        assert nodes and all(n.kwargs['prefix'] == START_PREFIX for n in nodes)
    r = subprocess.run([*shlex.split(START_PREFIX), sys.executable, '-c',
                        'import signal; print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN,'
                        ' signal.getsignal(signal.SIGTERM) is signal.SIG_IGN)'],
                       capture_output=True, text=True, timeout=60)
    assert r.stdout.split() == ['True', 'True'], r.stderr


@pytest.mark.parametrize('status', [1, 2, -9])
def test_a_failed_run_fails_the_launch(monkeypatch, status):
    """
    The supervisor's exit status decides the launch's.

    0: a Shutdown of the whole launch; anything else: an exception, which launch's loop turns
    into its return code 1 (launch.LaunchService.run_async), so `ros2 launch` exits 1.
    """
    _, actions = launch_nodes(monkeypatch, num_robots='3')
    (handler,) = [a.args[0] for a in actions if a.args and hasattr(a.args[0], 'kwargs')
                  and 'target_action' in a.args[0].kwargs]
    on_exit = handler.kwargs['on_exit']
    (emit,) = on_exit(types.SimpleNamespace(returncode=0), {})
    assert 'reason' in emit.kwargs['event'].kwargs            # a Shutdown of the whole launch
    with pytest.raises(RuntimeError, match=f'the run failed: the supervisor exited with status '
                                           f'{status}'):
        on_exit(types.SimpleNamespace(returncode=status), {})


def test_launch_file_starts_part_of_a_team(monkeypatch):
    """robots:=A:B and supervisor:=false / only, as formation-launch's subset options."""
    nodes, actions = launch_nodes(monkeypatch, num_robots='8', robots='4:8', supervisor='false')
    assert [n.kwargs['parameters'][2]['robot_id'] for n in nodes] == [4, 5, 6, 7]
    assert not any(a.args and hasattr(a.args[0], 'kwargs') and 'target_action' in a.args[0].kwargs
                   for a in actions)                  # no supervisor here: no end handler
    nodes, _ = launch_nodes(monkeypatch, num_robots='8', supervisor='only')
    assert [n.kwargs['executable'] for n in nodes] == ['supervisor']
    with pytest.raises(Exception, match='robots'):
        launch_nodes(monkeypatch, num_robots='8', robots='4:9')


def test_launch_file_groups_agents_per_process_as_the_launcher_does(monkeypatch):
    """
    The launch file starts the processes formation-launch --agents-per-process 2 does.

    Both use team_layout: a robot left alone is an agent process.
    """
    from formation_control.ros.launching.team_layout import agent_units
    nodes, _ = launch_nodes(monkeypatch, num_robots='5', agents_per_process='2')
    groups = nodes[1:]
    assert [n.kwargs['executable'] for n in groups] == ['agent_group', 'agent_group', 'agent']
    assert [n.kwargs['arguments'] for n in groups[:2]] == [['--robots', '0:2'],
                                                           ['--robots', '2:4']]
    assert groups[2].kwargs['parameters'][2]['robot_id'] == 4
    assert [len(ids) for ids in agent_units(5, 2).values()] == [2, 2, 1]
    assert all(n.kwargs['parameters'][1]['num_robots'] == 5 for n in groups)


@pytest.mark.parametrize('content, needle', [
    (None, 'No such file'), ('{"0": [1.0, 2.0', 'malformed JSON'),
    ('{"0": [1.0, NaN, 0.0]}', 'finite numbers'), ('[1, 2, 3]', 'JSON object'),
])
def test_a_bad_pose_file_for_an_agent_group_is_one_line(tmp_path, ros_env, content, needle):
    """formation-agent-group --poses FILE: exit 2 and one line naming the file, no traceback."""
    path = tmp_path / 'poses.json'
    if content is not None:
        path.write_text(content)
    r = subprocess.run([executables.command('formation-agent-group'), '--robots', '0:2', '--poses',
                        str(path)], env=ros_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and needle in lines[0], r.stderr


def test_the_discovery_range_is_localhost_unless_the_environment_sets_one():
    """A team on several computers sets SUBNET (or LOCALHOST with ROS_STATIC_PEERS) itself."""
    from formation_control.ros.launching.ros_env import private_domain_env
    assert private_domain_env({}, domain=5)['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    subnet = private_domain_env({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'}, domain=5)
    assert subnet['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET' and subnet['ROS_DOMAIN_ID'] == '5'


def test_launch_file_with_an_external_plant_adds_the_world_and_sim_time(monkeypatch):
    nodes, _ = launch_nodes(monkeypatch, num_robots='3', plant='external', realtime_factor='2')
    assert [n.kwargs['executable'] for n in nodes] == ['supervisor', 'world', 'agent', 'agent',
                                                       'agent']
    assert nodes[1].kwargs['parameters'][2] == {'publish_clock': True, 'realtime_factor': 2.0,
                                                'engine': 'kinematic'}
    assert all(n.kwargs['parameters'][1]['use_sim_time'] is True for n in nodes)
    assert all(n.kwargs['parameters'][1]['plant'] == 'external' for n in nodes)
    nodes, _ = launch_nodes(monkeypatch, num_robots='3', plant='external', lockstep='true')
    assert all(n.kwargs['parameters'][1]['lockstep'] is True for n in nodes)
    with pytest.raises(Exception, match='lockstep'):
        launch_nodes(monkeypatch, num_robots='3', lockstep='true')     # needs plant:=external
    nodes, _ = launch_nodes(monkeypatch, num_robots='3', plant='external', supervisor='false')
    assert 'world' not in [n.kwargs['executable'] for n in nodes]     # it goes with the supervisor


def test_launch_file_with_world_none_starts_no_world_and_keeps_wall_time(monkeypatch):
    nodes, _ = launch_nodes(monkeypatch, num_robots='3', plant='external', world='none')
    assert [n.kwargs['executable'] for n in nodes] == ['supervisor', 'agent', 'agent', 'agent']
    assert all('use_sim_time' not in n.kwargs['parameters'][1] for n in nodes)
    nodes, _ = launch_nodes(monkeypatch, num_robots='3', plant='external', world='none',
                            use_sim_time='true')
    assert all(n.kwargs['parameters'][1]['use_sim_time'] is True for n in nodes)


@pytest.mark.parametrize('args, needle', [
    ({'world': 'none'}, 'allowed with plant external'),
    ({'use_sim_time': 'true'}, 'allowed with plant external'),
    ({'plant': 'external', 'world': 'gazebo'}, "world 'gazebo' is invalid: allowed one of "
                                               'kinematic, bullet, none'),
    ({'plant': 'external', 'world': 'none', 'lockstep': 'true'}, 'world none is invalid with '
                                                                 'lockstep'),
    ({'plant': 'external', 'use_sim_time': 'true'}, 'use_sim_time is invalid with world '
                                                    'kinematic'),
])
def test_world_settings_that_cannot_work_are_refused(monkeypatch, args, needle):
    with pytest.raises(Exception, match=needle):
        launch_nodes(monkeypatch, num_robots='3', **args)


def test_launch_file_with_a_map_and_an_intruder(monkeypatch):
    nodes, _ = launch_nodes(monkeypatch, num_robots='2', map='config/maps/pillars.yaml',
                            intruder='-10,0,0,1')
    assert [n.kwargs['executable'] for n in nodes] == ['supervisor', 'intruder', 'agent',
                                                       'agent']
    assert nodes[1].kwargs['namespace'] == '/intruder_0'
    overrides = [n.kwargs['parameters'][1] for n in nodes]
    assert all(o['map'] == os.path.abspath('config/maps/pillars.yaml') for o in overrides)
    assert all(o['intruders'] == 1 and o['intruder'] == [-10.0, 0.0, 0.0, 1.0]
               for o in overrides)
    nodes, _ = launch_nodes(monkeypatch, num_robots='2', intruder='-10,0,0,1', supervisor='false')
    assert 'intruder' not in [n.kwargs['executable'] for n in nodes]   # with the supervisor
