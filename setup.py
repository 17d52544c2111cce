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
The ament_python package.

`colcon build` installs the ROS executables in lib/formation_control; `pip install .` puts
the formation-* commands on PATH (see README, "Two ways to install").
"""
from glob import glob
import sys

from setuptools import find_packages, setup

PACKAGE = 'formation_control'
COMMANDS = {
    'formation-sim': 'sim.cli:main',
    'formation-agent': 'ros.entry_points:agent',
    'formation-agent-group': 'ros.entry_points:agent_group',
    'formation-supervisor': 'ros.entry_points:supervisor',
    'formation-launch': 'ros.launching.launcher:main',
    'formation-world': 'ros.entry_points:world',
    'formation-intruder': 'ros.entry_points:intruder',
}
ROS_EXECUTABLES = ('agent', 'agent_group', 'supervisor', 'world', 'intruder')
# A pip build (wheel or editable) puts only the formation-* names on PATH; colcon's
# `setup.py install/develop` also installs the short names `ros2 run` expects, as the
# scripts in bin/: they enter formation_control.ros.entry_points at once, with none of the
# importlib.metadata look-up of a generated console-script wrapper before it (a Ctrl-C
# there would be a traceback, not a clean stop).
PIP_BUILD = any(cmd in sys.argv for cmd in ('bdist_wheel', 'editable_wheel', 'dist_info'))

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.py')),
        (f'share/{PACKAGE}/config', glob('config/*.yaml') + glob('config/*.xml')),
        (f'share/{PACKAGE}/config/maps', glob('config/maps/*')),
    ],
    install_requires=['setuptools', 'numpy', 'scipy', 'matplotlib', 'pillow', 'pyyaml',
                      'rosbags', 'mcap'],
    extras_require={
        # ROS 2 Jazzy from PyPI wheels, where there is no system ROS (a colcon workspace has it)
        'ros': ['ros-jazzy-rclpy[fastrtps]', 'ros-jazzy-geometry-msgs', 'ros-jazzy-std-msgs',
                'ros-jazzy-nav-msgs', 'ros-jazzy-rosgraph-msgs', 'ros-jazzy-visualization-msgs',
                'ros-jazzy-diagnostic-msgs'],
        # the bullet engine of formation-world (control/bullet_world.py)
        'physics': ['pybullet'],
        'test': ['pytest', 'hypothesis', 'pybullet', 'colcon-common-extensions',
                 'ros-jazzy-ament-package', 'mcap-ros2-support', 'ompl', 'shapely',
                 'flake8', 'flake8-builtins', 'flake8-comprehensions', 'flake8-docstrings',
                 'flake8-import-order', 'flake8-quotes', 'pydocstyle'],
    },
    zip_safe=True,
    maintainer='formation_control developers',
    maintainer_email='formation-control@example.com',
    description='Multi-robot formation control with bounded potential-function laws (ROS 2 Jazzy)',
    license='Apache-2.0',
    scripts=[] if PIP_BUILD else [f'bin/{name}' for name in ROS_EXECUTABLES],
    entry_points={'console_scripts': [
        f'{name} = {PACKAGE}.{target}' for name, target in COMMANDS.items()
    ]},
)
