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

"""The wire contract's message builders (formation_control.ros.wire), without a node."""
import math

from builtin_interfaces.msg import Time
from formation_control.core.formation_path import FormationPath
from formation_control.core.params import ConfigError
from formation_control.ros import health
from formation_control.ros.wire import (diagnostic_array, path_from_message, path_message,
                                        TELEMETRY, telemetry_values)
from nav_msgs.msg import Path
import pytest

WAYPOINTS = [0.0, 0.0, 30.0, 0.0, 30.0, 30.0, 10.0, 40.0]


def test_telemetry_goes_out_in_the_contracts_order():
    fields = {name: float(k) for k, name in enumerate(reversed(TELEMETRY))}
    values = telemetry_values(fields)
    assert values == [fields[name] for name in TELEMETRY]
    assert values[TELEMETRY.index('peers_heard')] == fields['peers_heard']


@pytest.mark.parametrize('change', [{'extra': 1.0}, {'yields': None}])
def test_telemetry_with_a_field_missing_or_unknown_is_refused(change):
    fields = dict.fromkeys(TELEMETRY, 0.0)
    fields.update(change)
    if change.get('yields', 0) is None:
        del fields['yields']
    with pytest.raises(KeyError, match='missing or unknown'):
        telemetry_values(fields)


def test_a_diagnostic_array_carries_each_status_as_given():
    msg = diagnostic_array(Time(sec=12, nanosec=5), [
        (health.WARN, 'formation_control: robot_3', 'control rate 40.0 Hz', '/robot_3',
         [('control rate [Hz]', '40.0'), ('peers heard', 7)])])
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 5)
    (status,) = msg.status
    assert status.level == bytes([health.WARN]) and status.hardware_id == '/robot_3'
    assert [(v.key, v.value) for v in status.values] == [('control rate [Hz]', '40.0'),
                                                         ('peers heard', '7')]


def test_a_path_message_carries_the_waypoints_start_and_speed_in_its_stamps():
    path = FormationPath.of(WAYPOINTS, 0.8)
    msg = path_message(path, [WAYPOINTS[k:k + 2] for k in range(0, 8, 2)],
                       Time(sec=100, nanosec=250_000_000))
    assert msg.header.frame_id == 'map' and len(msg.poses) == 4
    stamps = [p.header.stamp.sec + p.header.stamp.nanosec * 1e-9 for p in msg.poses]
    assert stamps[0] == 100.25 and all(b > a for a, b in zip(stamps, stamps[1:]))
    assert stamps[-1] == pytest.approx(100.25 + path.length / 0.8, abs=1e-9)
    yaw = 2 * math.atan2(msg.poses[0].pose.orientation.z, msg.poses[0].pose.orientation.w)
    assert yaw == pytest.approx(0.0) and msg.poses[2].pose.position.y == 30.0
    flat, speed, start = path_from_message(msg)
    assert flat == WAYPOINTS and start == 100.25 and speed == pytest.approx(0.8, rel=1e-9)
    assert path_from_message(Path()) is None                   # empty: fixed goals


@pytest.mark.parametrize('spoil, needle', [
    (lambda m: setattr(m.header, 'frame_id', 'odom'), "frame 'odom', allowed 'map'"),
    (lambda m: m.poses.pop() and m.poses.pop() and m.poses.pop(), 'one waypoint'),
    (lambda m: setattr(m.poses[1].pose.position, 'x', math.nan), 'not finite'),
    (lambda m: setattr(m.poses[-1].header, 'stamp', Time(sec=100)), 'not after the header'),
])
def test_a_bad_path_message_is_refused_naming_the_topic(spoil, needle):
    msg = path_message(FormationPath.of(WAYPOINTS, 0.8),
                       [WAYPOINTS[k:k + 2] for k in range(0, 8, 2)], Time(sec=100))
    spoil(msg)
    with pytest.raises(ConfigError) as error:
        path_from_message(msg)
    line = str(error.value)
    assert line.startswith('/formation/path is invalid: ') and needle in line
