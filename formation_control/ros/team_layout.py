"""How a team is laid out in processes, and how the scenario options of the command line
and of the launch file become node parameters: one pure module, shared by formation-launch
and launch/formation.launch.py so that both start the same processes."""
from ..core import params

# the scenario options both take, as (option / launch argument name, parameter name)
SCENARIO_OPTIONS = ('num_robots', 'seed', 'duration', 'controller', 'rate_hz')


def scenario_overrides(**given):
    """{parameter: value} of the scenario options given (None: not given)."""
    return {name: given[name] for name in SCENARIO_OPTIONS if given.get(name) is not None}


def agent_units(n, per_process):
    """{process name: robot ids}: one robot per process (agent_<i>), or agent groups of
    ``per_process`` consecutive robots (agents_<first>_<last>)."""
    if per_process < 1:
        raise params.ConfigError(f'agents_per_process {per_process} is invalid: allowed an '
                                 'integer >= 1')
    if per_process == 1:
        return {f'agent_{i}': [i] for i in range(n)}
    return {f'agents_{a}_{min(a + per_process, n) - 1}': list(range(a, min(a + per_process, n)))
            for a in range(0, n, per_process)}
