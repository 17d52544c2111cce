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

"""Declaring parameter tables (param_tables.py) on a node, with descriptors and ranges."""
import sys

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.parameter import Parameter

from ..core import params

ROS_TYPE = {bool: Parameter.Type.BOOL, int: Parameter.Type.INTEGER, float: Parameter.Type.DOUBLE,
            str: Parameter.Type.STRING, list: Parameter.Type.DOUBLE_ARRAY}


def descriptor(p, read_only=True):
    d = ParameterDescriptor(description=p.description, type=ROS_TYPE[p.kind].value,
                            additional_constraints=f'allowed {p.allowed()}', read_only=read_only)
    if p.kind is int and p.low is not None:
        d.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high), step=1)]
    elif p.kind is float and p.low is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(p.low),
                                                     to_value=float(p.high), step=0.0)]
    return d


def declare(node, table, dynamic=()):
    """
    Declare each Param of ``table``; return {name: value} of those that have a value.

    Raises ConfigError (naming the parameter and its range) for a rejected override.
    """
    values = {}
    for p in table:
        desc = descriptor(p, p.name not in dynamic)
        default = ROS_TYPE[p.kind] if p.kind is list and not p.default else p.default
        try:
            value = node.declare_parameter(p.name, default, desc).value
        except ParameterException as exc:
            given = _override(node, p.name)
            raise params.ConfigError(f"parameter '{p.name}' = {given!r} is invalid: allowed "
                                     f'{p.allowed()}{_decimal_hint(p, given)} '
                                     f'({type(exc).__name__})') from None
        if value is None:
            value = _empty_double_array(node, p.name, desc)
        values[p.name] = list(value) if p.kind is list else value
    return values


def _empty_double_array(node, name, desc):
    """
    Give a list parameter declared without a value its empty default.

    rclpy reads an empty list as a byte array and cannot declare an empty double array; and one
    parameter left unset empties rclpy's whole get_parameters answer (``ros2 param dump``
    prints ``{}``). rclpy's declare step, with the descriptor, sets it read-only or not as
    declared.
    """
    node._declare_parameter_common([Parameter(name, Parameter.Type.DOUBLE_ARRAY, [])],
                                   {name: desc})
    return []


def _decimal_hint(p, given):
    """
    Say how to write a double where ROS read an integer.

    ROS types a value by its spelling: 60 is an integer and [1, 2] an integer array, which a
    double or double-array parameter refuses.
    """
    if p.kind is list and isinstance(given, (list, tuple)) and given and \
            all(isinstance(v, int) and not isinstance(v, bool) for v in given):
        return (', written with decimal points: ROS reads '
                f"[{', '.join(map(str, given))}] as integers, write "
                f"[{', '.join(f'{v:.1f}' for v in given)}]")
    if p.kind is float and isinstance(given, int) and not isinstance(given, bool):
        return (f', written with a decimal point: ROS reads {given} as an integer, write '
                f'{given:.1f}')
    return ''


def _override(node, name):
    param = node._parameter_overrides.get(name)  # the value given on the command line or file
    return None if param is None else param.value


def exit_on_config_error(node_name, exc):
    """One line on stderr naming the problem, exit status 2."""
    print(f'{node_name}: error: {exc}', file=sys.stderr, flush=True)
    raise SystemExit(2)
