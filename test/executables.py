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
The package's commands wherever it is installed.

``pip install`` puts the formation-* commands on PATH; ``colcon build`` installs them in
<prefix>/lib/formation_control, which is not on PATH (``ros2 run`` looks there), so a
``colcon test`` finds them through the ament index.
"""
import os
from pathlib import Path
import shutil

PACKAGE = 'formation_control'
# the nodes' modules, for python -m
AGENT_MODULE = 'formation_control.ros.agent.agent_node'
SUPERVISOR_MODULE = 'formation_control.ros.supervisor.supervisor_node'


def colcon_prefix():
    """Return the package's install prefix from the ament index, or None outside one."""
    for prefix in filter(None, os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)):
        marker = Path(prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages'
        if (marker / PACKAGE).exists():
            return Path(prefix)
    return None


def find(name):
    """Return the path of the command ``name`` (e.g. formation-sim), or None."""
    found = shutil.which(name)
    if found:
        return found
    prefix = colcon_prefix()
    path = prefix / 'lib' / PACKAGE / name if prefix else None
    return str(path) if path and os.access(path, os.X_OK) else None


def command(name):
    """Return the path of the command ``name``; a clear error if the package is not installed."""
    found = find(name)
    if found is None:
        raise FileNotFoundError(f'{name} is neither on PATH nor in lib/{PACKAGE} of a prefix in '
                                'AMENT_PREFIX_PATH: install the package (pip install ., or '
                                'colcon build and source install/setup.bash)')
    return found
