#!/usr/bin/env python3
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
Write config/formation.yaml from the parameter tables, or check that it is up to date.

    python3 scripts/parameter_file.py           # rewrites config/formation.yaml
    python3 scripts/parameter_file.py --check   # exit 1 if the file differs from the tables

One section per table: the team's parameters (param_tables.LAYERS, layer by layer, each
saying which nodes read it; formation-sim and formation-launch read them all) under ``/**``,
then each node's own under its node name
(``/**/agent`` matches every /robot_<i>/agent), commented out: a node's own section takes
precedence over ``-p`` on the command line (measured with Jazzy's rclpy, whatever the
order) and over a launch file's values, so a value there would pin robot_id or out_dir for
every node. Each parameter has its description and allowed range in a comment above it. A
list whose default is empty is a comment too: an empty list in a ROS parameter file is read
as a byte array, which a double-array parameter refuses.
"""
import argparse
from pathlib import Path
import sys
import textwrap

from formation_control.core.param_tables import (AGENT_TABLE, INTRUDER_TABLE, LAYERS,
                                                 NODE_LAYERS, SUPERVISOR_TABLE, WORLD_TABLE)

WIDTH = 99       # the longest line, commented-out sections included
FILE = Path(__file__).resolve().parents[1] / 'config' / 'formation.yaml'
HEADER = """\
# formation_control parameters, every one with its default: the paper's 8-robot scenario
# (docs/math.md S5). Written by scripts/parameter_file.py from the parameter tables; edit
# the tables, not this file. Use: ros2 run formation_control <node> --ros-args
# --params-file config/formation.yaml; formation-sim and formation-launch --config read the
# /** section.
"""
NODES = (
    ('/**/agent', 'each agent node (/robot_<i>/agent), alone or in an agent group',
     AGENT_TABLE),
    ('/**/supervisor', 'the supervisor node', SUPERVISOR_TABLE),
    ('/**/world', 'the world node (plant:=external)', WORLD_TABLE),
    ('/**/intruder', 'the intruder node (/intruder_0/intruder)', INTRUDER_TABLE),
)


def value(p):
    """Return the YAML text of ``p``'s default, as ROS reads it back with ``p``'s type."""
    v = p.default
    if p.kind is bool:
        return 'true' if v else 'false'
    if p.kind is float:
        return repr(float(v))
    if p.kind is list:
        return '[' + ', '.join(repr(float(x)) for x in v) + ']'
    if p.kind is str:
        return repr(v) if v == '' or v != v.strip() or ':' in v else v
    return str(v)


def entry(p):
    """Return the lines of one parameter: its description and range, then its value."""
    lines = textwrap.wrap(f'{p.description}; allowed {p.allowed()}', WIDTH - 2,
                          initial_indent='    # ', subsequent_indent='    #   ')
    if p.kind is list and not p.default:
        return lines + [f'    # {p.name}: [...]    (default: empty; leave out, or give values)']
    return lines + [f'    {p.name}: {value(p)}']


def section(scope, layers):
    """Return the lines of one section: its scope, then each layer's (comment, table)."""
    lines = [f'{scope}:', '  ros__parameters:']
    for comment, table in layers:
        if comment:
            lines += textwrap.wrap(comment, WIDTH - 2, initial_indent='    # -- ',
                                   subsequent_indent='    #    ')
        for p in table:
            lines += entry(p)
    return lines


def readers(table):
    """Return which nodes declare every parameter of ``table``, as a phrase."""
    names = {p.name for p in table}
    nodes = [node for node, declared in NODE_LAYERS.items()
             if names <= {p.name for p in declared}]
    if not nodes:
        return 'read by no node (formation-sim only)'
    return 'read by the ' + ' and '.join(', '.join(nodes).rsplit(', ', 1))


def text():
    """Return the whole parameter file."""
    out = [HEADER.rstrip('\n'), '', '# the team, layer by layer (formation-sim and '
           'formation-launch read every layer)']
    out += section('/**', [(f'{name}: {what}; {readers(table)}', table)
                           for name, what, table in LAYERS])
    shared = {p.name for _, _, table in LAYERS for p in table}
    for scope, who, table in NODES:
        own = [p for p in table if p.name not in shared]
        out += ['', *textwrap.wrap(f'{who}: its own parameters, at their defaults (uncomment to '
                                   'set one for every such node; the section then overrides -p '
                                   'and the launch file)', WIDTH, initial_indent='# ',
                                   subsequent_indent='# ')]
        out += [f'# {line}' for line in section(scope, [('', own)])]
    return '\n'.join(out) + '\n'


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--check', action='store_true',
                        help=f'exit 1 if {FILE.name} differs from the tables')
    args = parser.parse_args(argv)
    if args.check:
        if FILE.read_text() != text():
            print(f'{FILE} is out of date: run python3 scripts/parameter_file.py',
                  file=sys.stderr)
            return 1
        return 0
    FILE.write_text(text())
    return 0


if __name__ == '__main__':
    sys.exit(main())
