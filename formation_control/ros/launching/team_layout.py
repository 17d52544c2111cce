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
import math

from ...core import params

# The launch file starts every node through this prefix: SIGINT and SIGTERM ignored until the
# node's own handler is in (ros/entry_points.py, stop_request.py). An ignored signal stays ignored
# across exec and Python leaves it so: a Ctrl-C during Python's own start-up is dropped
# instead of a KeyboardInterrupt traceback, and launch's SIGTERM 5 s later stops the node
# cleanly. (formation-launch blocks the signals instead: a stop during start-up is delivered
# once the handler is in.) Left: the shell's own start, until its trap.
START_PREFIX = 'sh -c \'trap "" INT TERM; exec "$0" "$@"\''
WORLDS = ('kinematic', 'bullet', 'none')     # what drives the cars of an external plant
LOCALHOST_PROCESSES = 30  # with a test's or a benchmark's probe, under the ~32 of math S7
# the scenario options both take (option / launch argument and parameter name)
SCENARIO_OPTIONS = ('num_robots', 'seed', 'duration', 'settle_time', 'controller', 'rate_hz',
                    'plant', 'lockstep', 'map', 'intruder', 'intruders', 'formation_path',
                    'formation_speed', 'formation_start')


def scenario_overrides(**given):
    """{parameter: value} of the scenario options given (None: not given)."""
    return {name: given[name] for name in SCENARIO_OPTIONS if given.get(name) is not None}


def agent_units(n, per_process, robots=None):
    """
    Return {process name: robot ids} for ``robots`` (a range of ids; default all n).

    One robot per process (agent_<i>), or agent groups of ``per_process`` consecutive robots
    (agents_<first>_<last>).
    """
    if per_process < 1:
        raise params.ConfigError(f'agents_per_process {per_process} is invalid: allowed an '
                                 'integer >= 1')
    ids = list(range(n) if robots is None else robots)
    return {(f'agent_{chunk[0]}' if len(chunk) == 1 else f'agents_{chunk[0]}_{chunk[-1]}'): chunk
            for chunk in (ids[k:k + per_process] for k in range(0, len(ids), per_process))}


def robot_subset(option, text, n):
    """Parse ``text`` 'A:B' into the robots A..B-1 of a team of n; empty: all of them."""
    if not text:
        return range(n)
    robots = params.parse_range(option, text)
    if robots.stop > n:
        raise params.ConfigError(f'{option} {text!r} is invalid for {n} robots: allowed A:B '
                                 f'with B <= num_robots = {n}')
    return robots


def world_mode(cfg, world, use_sim_time):
    """
    Return (a world node drives the cars, every node on sim time) for an external plant.

    ``world`` (WORLDS): kinematic or bullet, formation-world with that engine, which owns
    /clock; none, the robots' own drivers, on wall time unless ``use_sim_time``. A
    ConfigError for ``world: none`` or ``use_sim_time`` without an external plant, for
    lockstep without the world node (it owns the steps), and for ``use_sim_time`` with the
    world node (which owns /clock).
    """
    external = cfg.plant == 'external'
    invalid = 'world none and use_sim_time are invalid with plant'
    if world not in WORLDS:
        raise params.ConfigError(f'world {world!r} is invalid: allowed one of '
                                 f"{', '.join(WORLDS)}")
    if (world == 'none' or use_sim_time) and not external:
        raise params.ConfigError(f'{invalid} {cfg.plant!r}: allowed with plant external')
    if world == 'none' and cfg.lockstep:
        raise params.ConfigError('world none is invalid with lockstep: allowed world kinematic '
                                 'or bullet (the world node owns the steps)')
    if use_sim_time and world != 'none':
        raise params.ConfigError(f'use_sim_time is invalid with world {world}: allowed with '
                                 'world none (the world node owns /clock itself)')
    with_world = external and world != 'none'
    return with_world, with_world or use_sim_time


def check_discovery(n, per_process, shm):
    """
    Refuse a layout that LOCALHOST discovery cannot serve.

    LOCALHOST discovery finds only ~32 participants (math S7): a layout of more than
    LOCALHOST_PROCESSES processes (the supervisor and a probe included) is refused.
    """
    processes = len(agent_units(n, per_process)) + 1
    if shm or processes <= LOCALHOST_PROCESSES:
        return
    raise params.ConfigError(
        f'--agents-per-process {per_process} is invalid for {n} robots: {processes} processes, '
        f'LOCALHOST discovery finds about {LOCALHOST_PROCESSES}; allowed --agents-per-process '
        f'>= {math.ceil(n / (LOCALHOST_PROCESSES - 1))}, or --shm')
