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
How a team is laid out in processes, and the scenario options as node parameters.

One pure module, shared by formation-launch and launch/formation.launch.py so that both
start the same processes.
"""
from ..core import params

# the scenario options both take, as (option / launch argument name, parameter name)
SCENARIO_OPTIONS = ('num_robots', 'seed', 'duration', 'controller', 'rate_hz')


def scenario_overrides(**given):
    """{parameter: value} of the scenario options given (None: not given)."""
    return {name: given[name] for name in SCENARIO_OPTIONS if given.get(name) is not None}


def agent_units(n, per_process):
    """
    Return {process name: robot ids}.

    One robot per process (agent_<i>), or agent groups of ``per_process`` consecutive robots
    (agents_<first>_<last>).
    """
    if per_process < 1:
        raise params.ConfigError(f'agents_per_process {per_process} is invalid: allowed an '
                                 'integer >= 1')
    if per_process == 1:
        return {f'agent_{i}': [i] for i in range(n)}
    return {f'agents_{a}_{min(a + per_process, n) - 1}': list(range(a, min(a + per_process, n)))
            for a in range(0, n, per_process)}
