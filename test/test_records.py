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
The run folder's records without ROS.

The crash-safe bag and the summary rebuilt from the CSVs (what formation-launch writes
when the supervisor dies).
"""
import json

from formation_control.core import params
from formation_control.core.metrics import goal_errors, Metrics
from formation_control.ros.launching.report import complete_records
from formation_control.ros.records.bag_recorder import BagRecorder, recover_bag
from formation_control.ros.records.run_summary import from_csvs, verdict
from formation_control.ros.supervisor.team_sampler import TeamSampler
import numpy as np
import pytest
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime
import run_folder

LATCHED = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
              QosTime(0, 0), QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)
TOPICS = {'/robot_0/goal': ('geometry_msgs/msg/Pose2D', [LATCHED]),
          '/formation/status': ('std_msgs/msg/String', [LATCHED])}


def test_a_bag_killed_before_its_first_part_closed_is_still_a_bag(tmp_path):
    """
    A bag killed before its first part closed is still a bag.

    The recorder's part 0 is complete from the start: recovering a recorder that was never
    closed gives a bag with every topic and its QoS, and no message.
    """
    BagRecorder(str(tmp_path / 'bag'), TOPICS)           # killed: never closed
    assert recover_bag(str(tmp_path / 'bag'))
    messages, meta = run_folder.bag_messages(tmp_path / 'bag')
    assert messages == {} and meta['message_count'] == 0
    assert meta['ros_distro'] == 'jazzy'
    topics = {t['topic_metadata']['name']: t['topic_metadata']
              for t in meta['topics_with_message_count']}
    assert set(topics) == set(TOPICS)
    assert topics['/robot_0/goal']['offered_qos_profiles'][0]['durability'] == 'transient_local'
    assert not (tmp_path / 'bag.parts').exists()


def write_parts(path, parts=5, per_part=40):
    """Record ``parts`` full parts of goals and status; return the recorder, the messages."""
    from geometry_msgs.msg import Pose2D
    from rclpy.serialization import serialize_message
    from std_msgs.msg import String
    recorder, sent = BagRecorder(path, TOPICS, part_seconds=1e9), []
    for k in range(parts * per_part):
        topic, msg = (('/robot_0/goal', Pose2D(x=float(k))) if k % 3 else
                      ('/formation/status', String(data=f'status {k}')))
        sent.append((topic, 10_000 + k, serialize_message(msg)))
        recorder.write(topic, sent[-1][2], sent[-1][1])
        if k % per_part == per_part - 1:
            recorder._rotate()                      # as part_seconds passing does
    return recorder, sent


def read_bag(path):
    from rosbags.highlevel import AnyReader
    with AnyReader([path]) as reader:
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()], qos


@pytest.mark.parametrize('crash', [False, True], ids=['closed', 'recovered after a crash'])
def test_the_parts_merge_into_one_bag_in_order_with_their_qos(tmp_path, crash):
    recorder, sent = write_parts(str(tmp_path / 'bag'))
    if crash:
        assert recover_bag(str(tmp_path / 'bag'))
    else:
        recorder.close()
    got, qos = read_bag(tmp_path / 'bag')
    assert got == sent and not (tmp_path / 'bag.parts').exists()
    assert qos['/robot_0/goal'] == [LATCHED] and qos['/formation/status'] == [LATCHED]


def test_a_bag_killed_while_its_first_part_opened_is_an_empty_bag(tmp_path):
    """Killed inside the writer's open: part 0 an empty file and no metadata; still a bag."""
    part = tmp_path / 'bag.parts' / 'part_00000'
    part.mkdir(parents=True)
    (part / 'part_00000.mcap').write_bytes(b'')
    assert recover_bag(str(tmp_path / 'bag'))
    messages, meta = run_folder.bag_messages(tmp_path / 'bag')
    assert messages == {} and meta['message_count'] == 0 and meta['ros_distro'] == 'jazzy'
    assert not (tmp_path / 'bag.parts').exists()


def test_a_supervisor_killed_before_it_recorded_anything_leaves_a_run_folder(tmp_path):
    """formation-launch completes an empty folder: an empty bag, a summary of no sample."""
    complete_records(str(tmp_path), params.validate({'num_robots': 3}))
    messages, meta = run_folder.bag_messages(tmp_path / 'bag')
    assert messages == {} and meta['message_count'] == 0
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert summary['started'] is False and summary['converged'] is False
    assert summary['collisions'] == 0 and summary['min_separation'] is None
    assert summary['written_by'].startswith('formation-launch')
    assert run_folder.check(tmp_path) == []


def test_the_summary_rebuilt_from_the_csvs_agrees_with_the_supervisors_metrics(tmp_path):
    """
    The summary rebuilt from the CSVs agrees with the supervisor's Metrics.

    Two robots converge at t = 1.5 s: the CSVs the supervisor writes, read back, give the
    verdict its Metrics gave (a torn last row is dropped, as a kill leaves it).
    """
    from formation_control.ros.records.run_records import RunRecords
    cfg = params.validate({'num_robots': 2, 'formation': 'poses',
                           'formation_poses': [3.0, 0.0, 0.0, -3.0, 0.0, 0.0]})
    goals = np.array([[3.0, 0.0, 0.0], [-3.0, 0.0, 0.0]])
    records = RunRecords(str(tmp_path / 'run'), 2, [])
    metrics = Metrics(goals)
    for k in range(40):
        t = 0.1 * k
        approach = max(0.0, 1.5 - t)          # at the goals from t = 1.5 s on
        poses = goals + np.array([[-approach, 0.05, 0.0], [approach, -0.05, 0.0]])
        poses[:, 1] *= approach > 0
        metrics.observe(t, poses)
        records.sample(t, poses, *goal_errors(poses, goals))
    records.close()
    folder = tmp_path / 'run'
    with open(folder / 'goal_errors.csv', 'a', encoding='utf-8') as fh:
        fh.write('4.0000,0.1')                 # a row cut by the kill
    rebuilt = from_csvs(str(folder), cfg, {'lost': [1], 'started': True})
    expected = metrics.summary()
    for key in ('converged', 'collisions'):
        assert rebuilt[key] == expected[key]
    for key in ('t_conv', 'min_separation', 'max_position_error', 'max_heading_error_deg'):
        assert abs(rebuilt[key] - expected[key]) < 1e-5, key
    assert rebuilt['t_conv'] == 1.5 and rebuilt['lost_robots'] == [1]
    assert rebuilt['written_by'].startswith('formation-launch')
    json.dumps(rebuilt, allow_nan=False)        # valid JSON


class SampleLog:
    """Stands in for RunRecords: keeps each sample's time."""

    def __init__(self):
        self.times = []

    def sample(self, t, poses, pos_err, head_err):
        self.times.append(t)


def test_lockstep_samples_are_whole_steps_at_the_record_rate():
    """
    A step is sampled once every robot's odometry of its stamp is in, newer than the last.

    50 Hz steps recorded at 10 Hz: steps 0, 5, 10 of 0..12; a robot's odometry of a step
    alone, or an old stamp again, completes nothing.
    """
    cfg = params.validate({'num_robots': 2, 'rate_hz': 50.0, 'duration': 1.0})
    log = SampleLog()
    sampler = TeamSampler(cfg, np.zeros((2, 3)), None, log, 10.0)
    step = 20_000_000                                  # ns
    completed, sampled = [], []
    for k in range(13):
        assert not sampler.odometry(0, (0.1 * k, 0.0, 0.0), k * step)
        completed.append(sampler.odometry(1, (5.0, 0.0, 0.0), k * step))
        assert not sampler.odometry(1, (5.0, 0.0, 0.0), k * step)    # the same step again
        due = sampler.step_due(0)
        if due is not None:
            sampled.append(k)
            sampler.take(*due)
            assert due[1][0, 0] == pytest.approx(0.1 * k)
    assert all(completed) and sampled == [0, 5, 10]
    assert log.times == pytest.approx([0.0, 0.1, 0.2])


def late_and_exact_samplers():
    """Two samplers of poses heard 50 ms late at 0.8 m/s: without and with their stamps."""
    from formation_control.core.formation_path import FormationPath
    cfg = params.validate({'num_robots': 2, 'duration': 30.0})
    path = FormationPath.of([0.0, 0.0, 50.0, 0.0], 0.8, start=1.0)
    offsets = np.array([[0.0, 2.0], [0.0, -2.0]])
    late, exact = (TeamSampler(cfg, path.end_slots(offsets), None, SampleLog(), 10.0,
                               (path, offsets)) for _ in range(2))
    for t in np.arange(2.0, 10.0, 0.1):
        said = path.slots(t - 0.05, offsets)[0]            # where they were 50 ms ago
        late.take(t, said)
        exact.take(t, said, stamped=np.column_stack([np.full(2, t - 0.05), said[:, :2]]))
    return late, exact


def test_slot_errors_take_each_robot_where_it_said_it_was_when():
    """4 cm off the slots now, 0 at their own stamps."""
    late, exact = late_and_exact_samplers()
    assert late.measures()['formation_error']['slot']['median'] == pytest.approx(0.04)
    assert exact.measures()['formation_error']['slot']['max'] < 1e-6


def test_fig6_draws_the_slot_errors_as_measured():
    import matplotlib.pyplot as plt
    from formation_control.sim.figures import formation_error
    for sampler, expected in zip(late_and_exact_samplers(), (0.04, 0.0)):
        t = sampler.history.arrays()[0]
        _, ax = plt.subplots()
        formation_error(ax, sampler.trace(t, sampler.measures()['formation_error']))
        drawn = np.concatenate([segment[:, 1] for segment in ax.collections[0].get_segments()])
        assert len(drawn) == 2 * 80 and np.allclose(drawn, expected, atol=1e-6)
        plt.close('all')


def test_the_last_telemetry_says_where_each_robot_was_and_when():
    from formation_control.ros.supervisor.last_heard import LastHeard
    from formation_control.ros.wire import telemetry_values, TELEMETRY
    heard = LastHeard(2, 0)
    assert heard.stamped(100.0) is None                     # robot 1 not heard yet
    for i in range(2):
        fields = dict.fromkeys(TELEMETRY, 0.0)
        fields.update(pose_time=103.5 + i, send_time=110.0, x=1.0 + i, y=-2.0)
        heard.telemetry[i] = telemetry_values(fields)
    assert heard.stamped(100.0).tolist() == [[3.5, 1.0, -2.0], [4.5, 2.0, -2.0]]


@pytest.mark.parametrize('events, said', [
    ([[5.0, 1, 'lost'], [5.0, 2, 'lost'], [6.0, 2, 'back']],
     'robots 1, 2 went silent, robot 2 came back'),
    ([[5.0, 1, 'lost'], [5.0, 2, 'lost'], [6.0, 1, 'back'], [6.0, 2, 'back']],
     'robots 1, 2 went silent and all came back'),
    ([[5.0, 3, 'lost'], [6.0, 3, 'back'], [7.0, 3, 'lost']], 'robot 3 went silent, none came'),
])
def test_the_verdict_names_the_robots_that_went_silent_and_those_heard_again(events, said):
    summary = {'t_conv': None, 'min_separation': None, 'converged': False, 'collisions': 0,
               'lost_robots': [], 'lost_events': events}
    assert f'(during the run: {said}' in verdict(summary)
