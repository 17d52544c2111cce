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
from builtin_interfaces.msg import Time
from formation_control.ros import health
from formation_control.ros.wire import diagnostic_array, TELEMETRY, telemetry_values
import pytest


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
