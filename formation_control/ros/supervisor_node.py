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
The supervisor node: the formation's goals, the run's records, the verdict.

It publishes each robot's goal (the formation), records what the team does, and reports
convergence, minimum separation, collisions and robots gone silent.

    ros2 run formation_control supervisor --ros-args -p out_dir:=run_out \
        --params-file config/formation.yaml            # or: formation-supervisor --ros-args ...

The formation can be changed at run time through its parameters (formation,
formation_radius, formation_spacing, formation_poses), e.g. with
`ros2 param set /supervisor formation line`: the goals are re-published and the team re-forms.
"""
import json
import math
import os
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose2D
from nav_msgs.msg import OccupancyGrid, Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rclpy.time import Time
from std_msgs.msg import Float64MultiArray, String
from visualization_msgs.msg import MarkerArray

from . import health, ros_params
from .liveness import Liveness
from .markers import obstacle_marker, team_markers
from .run_records import RunRecords
from .run_summary import exit_status, verdict
from .spinning import run
from .wire import (diagnostic_array, DIAGNOSTICS, DIAGNOSTICS_PERIOD, DIAGNOSTICS_QOS,
                   drive_qos, GOAL, GOAL_QOS, intruder_topic, MAP, map_message, MAP_QOS,
                   MARKERS, ODOM, odometry_pose, POSE, pose_is_finite, POSE_QOS,
                   recorded_topics, robot_topic, STATUS, TELEMETRY, telemetry_is_valid,
                   telemetry_qos, TELEMETRY_TOPIC, VIEW_QOS)
from ..core import formations, occupancy_map, params
from ..core.metrics import goal_errors, Metrics, within_tolerance
from ..sim.recording import History

PROGRESS_EVERY = 5.0       # s between the lines that say the records are still being closed
FORMATION_PARAMS = ('formation', 'formation_radius', 'formation_spacing', 'formation_poses')
SUPERVISOR_TABLE = (
    params.Param('out_dir', '', str, "folder for the run's records (an existing run is never "
                 'overwritten: DIR.2, ...); empty: $ROS_HOME/formation_control/'
                 'run_<date>_<time>, ROS_HOME ~/.ros'),
    params.Param('record_rate_hz', 20.0, float, 'sampling rate of distances.csv, goal_errors.csv',
                 0.0, 1000.0, True),
    params.Param('start_timeout', 30.0, float,
                 'seconds to wait for every agent to hear every other before the goals go out',
                 0.0, 3600.0),
    params.Param('lost_after', 0.5, float, 'a robot not heard from this long [s] is lost '
                 '(checked every lost_after / 5)', 0.0, 3600.0, True),
)


def default_run_folder():
    """
    Return $ROS_HOME/formation_control/run_<date>_<time>.

    ROS_HOME defaults to ~/.ros, as for ROS 2's own logs.
    """
    home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return os.path.join(home, 'formation_control', time.strftime('run_%Y%m%d_%H%M%S'))


def formation_overrides(changed):
    """{name: value} of the formation parameters among ``changed`` ROS parameters."""
    return {p.name: (list(p.value) if p.name == 'formation_poses' else p.value)
            for p in changed if p.name in FORMATION_PARAMS}


class Robot:
    """The supervisor's view of one robot."""

    __slots__ = ('pose', 'telemetry')

    def __init__(self):
        self.pose = None
        self.telemetry = None


class SupervisorNode(Node):
    def __init__(self):
        super().__init__('supervisor')
        values = ros_params.declare(self, params.TABLE, dynamic=FORMATION_PARAMS)
        own = ros_params.declare(self, SUPERVISOR_TABLE)
        self.cfg = params.validate(values)
        self.own = own
        n = self.cfg.num_robots
        self.goals = formations.make(self.cfg)
        self.robots = [Robot() for _ in range(n)]
        self.records = RunRecords(own['out_dir'] or default_run_folder(), n,
                                  recorded_topics(n, self.cfg.intruders), self.cfg.body)
        self.obstacles = occupancy_map.of_config(self.cfg)
        self.metrics = Metrics(self.goals, self.obstacles,
                               (self.cfg.turning_radius, self.cfg.gain_c), body=self.cfg.body,
                               collision_distance=self.cfg.collision_distance)
        self.history = History(round(self.cfg.duration * own['record_rate_hz']) + 1)
        self.intruder_history = History(round(self.cfg.duration * own['record_rate_hz']) + 1)
        self.goal_pubs = [self.create_publisher(Pose2D, robot_topic(i, GOAL), GOAL_QOS)
                          for i in range(n)]
        if self.obstacles is not None:       # latched: every agent, late or not, takes it in
            self.map_pub = self.create_publisher(OccupancyGrid, MAP, MAP_QOS)
            grid = map_message(self.obstacles, self.get_clock().now().to_msg())
            self.map_pub.publish(grid)
            self.record(MAP, grid)
        self.intruders = [None] * self.cfg.intruders     # their last poses, for the metrics
        for k in range(self.cfg.intruders):
            self.create_subscription(Pose2D, intruder_topic(k),
                                     lambda m, k=k: self.on_intruder(k, m), POSE_QOS)
        for i in range(n):
            self.create_subscription(Pose2D, robot_topic(i, POSE),
                                     lambda m, i=i: self.on_pose(i, m), POSE_QOS)
            self.create_subscription(Float64MultiArray, robot_topic(i, TELEMETRY_TOPIC),
                                     lambda m, i=i: self.on_telemetry(i, m),
                                     telemetry_qos(self.cfg))
        # lockstep: the records are sampled on the world's steps, from its odometry
        self.step_poses = np.full((n, 3), np.nan)
        self.step_stamps = np.full(n, -1, dtype=np.int64)
        self.last_step = -1
        self.steps_per_record = self.cfg.rate_hz / own['record_rate_hz']
        if self.cfg.lockstep:
            for i in range(n):
                self.create_subscription(Odometry, robot_topic(i, ODOM),
                                         lambda m, i=i: self.on_odometry(i, m),
                                         drive_qos(self.cfg))
        self.marker_pub = self.create_publisher(MarkerArray, MARKERS, VIEW_QOS)
        self.markers_sent = 0
        self.status_pub = self.create_publisher(String, STATUS, VIEW_QOS)
        self.health_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        self.create_subscription(DiagnosticArray, DIAGNOSTICS,       # every node's, recorded
                                 lambda m: self.record(DIAGNOSTICS, m), DIAGNOSTICS_QOS)
        self.add_on_set_parameters_callback(self.check_formation)
        self.add_post_set_parameters_callback(self.apply_formation)
        self.t0 = None               # when the goals first went out
        self.created = self.get_clock().now()
        self.liveness = Liveness(n, own['lost_after'])
        self.lost_events = []        # [t, robot, 'lost' | 'back'], t from the start [s]
        self.duplicates = set()
        self.finished = False
        self.exit_status = 0         # set with the verdict (run_summary.exit_status)
        self.create_timer(1.0 / own['record_rate_hz'], self.sample)
        self.create_timer(DIAGNOSTICS_PERIOD, self.report)      # status, log, /diagnostics
        self.create_timer(own['lost_after'] / 5, self.watch)
        self.create_timer(0.2, self.publish_markers)
        self.get_logger().info(f'{n} robots, formation {self.cfg.formation}, recording to '
                               f'{self.records.folder}')

    # -- time ----------------------------------------------------------------------------
    def elapsed(self, since):
        return (self.get_clock().now() - since).nanoseconds * 1e-9

    def run_time(self):
        """Seconds since the goals went out (0 before); lockstep: to the last step."""
        if self.cfg.lockstep and self.t0:
            return (self.last_step - self.t0.nanoseconds) * 1e-9
        return self.elapsed(self.t0) if self.t0 else 0.0

    def now_ns(self):
        return self.get_clock().now().nanoseconds

    def seconds(self):
        return self.now_ns() * 1e-9

    def record(self, topic, msg):
        self.records.bag_write(topic, serialize_message(msg), self.now_ns())

    # -- goals ---------------------------------------------------------------------------
    def publish_goals(self):
        for i, pub in enumerate(self.goal_pubs):
            msg = Pose2D(x=float(self.goals[i, 0]), y=float(self.goals[i, 1]),
                         theta=float(self.goals[i, 2]))
            pub.publish(msg)
            self.record(robot_topic(i, GOAL), msg)

    def begin(self, t0):
        """Start the run at ``t0``: the goals go out, and silence counts from then."""
        self.t0 = t0
        self.liveness.start(self.seconds())
        self.publish_goals()

    def check_formation(self, changed):
        """Reject a formation that cannot be built, naming the parameter."""
        overrides = formation_overrides(changed)
        try:
            formations.make(params.validate(overrides, self.cfg))
        except params.ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def apply_formation(self, changed):
        overrides = formation_overrides(changed)
        if not overrides:
            return
        self.cfg = params.validate(overrides, self.cfg)
        self.goals = formations.make(self.cfg)
        self.metrics.set_goals(self.goals)
        self.get_logger().info(f'new formation {self.cfg.formation}: goals re-published')
        if self.t0 is not None:
            self.publish_goals()

    # -- messages in ---------------------------------------------------------------------
    def on_pose(self, i, msg):
        self.record(robot_topic(i, POSE), msg)
        if not pose_is_finite(msg):
            return
        self.robots[i].pose = (msg.x, msg.y, msg.theta)
        self.liveness.heard(i, self.seconds())

    def on_intruder(self, k, msg):
        self.record(intruder_topic(k), msg)
        if pose_is_finite(msg):
            self.intruders[k] = (msg.x, msg.y, msg.theta)

    def on_telemetry(self, i, msg):
        self.record(robot_topic(i, TELEMETRY_TOPIC), msg)
        if not telemetry_is_valid(msg):
            return
        self.robots[i].telemetry = msg.data
        data = dict(zip(TELEMETRY, msg.data))
        self.metrics.bound(np.array(data['phi']), np.array([data['v'], data['omega']]))

    def on_odometry(self, i, msg):
        """Lockstep: collect the world's odometry of one step; a complete step is sampled."""
        pose = odometry_pose(msg)
        if pose is None:
            return
        self.step_poses[i] = pose
        self.step_stamps[i] = Time.from_msg(msg.header.stamp).nanoseconds
        stamp = self.step_stamps[0]
        if stamp > self.last_step and np.all(self.step_stamps == stamp):
            self.last_step = stamp
            self.on_step(stamp)

    def on_step(self, stamp):
        """
        Lockstep: the step at ``stamp`` [ns] is complete.

        The first sends the goals (the world waits for every robot's command, which waits for
        its goal: the run starts at that step); then the first step at or after each
        1 / record_rate_hz is sampled.
        """
        if self.finished:
            return
        if self.t0 is None:
            self.begin(Time(nanoseconds=int(stamp), clock_type=self.get_clock().clock_type))
            return
        steps = round((stamp - self.t0.nanoseconds) * 1e-9 * self.cfg.rate_hz)
        if math.floor(steps / self.steps_per_record + 1e-9) > \
                math.floor((steps - 1) / self.steps_per_record + 1e-9):
            self.take_sample(steps / self.cfg.rate_hz, self.step_poses.copy())

    # -- periodic work -------------------------------------------------------------------
    def ready(self):
        """Every agent heard, and every agent hears all the others."""
        n = len(self.robots)
        heard = TELEMETRY.index('peers_heard')
        return all(r.telemetry is not None and r.telemetry[heard] >= n - 1 for r in self.robots)

    def sample(self):
        if self.finished or self.cfg.lockstep:      # lockstep: sampled on the steps
            return
        if self.t0 is None:
            if self.ready() or self.elapsed(self.created) > self.own['start_timeout']:
                if not self.ready():
                    self.get_logger().warn('not every agent hears every other; starting anyway')
                self.begin(self.get_clock().now())
            return
        if any(r.pose is None for r in self.robots):
            return
        self.take_sample(self.elapsed(self.t0), np.array([r.pose for r in self.robots]))

    def take_sample(self, t, poses):
        """Record the team at run time ``t``; the run is over at ``duration``."""
        if t >= self.cfg.duration:
            self.finish('completed')
            return
        self.metrics.observe(t, poses)
        heard = [p for p in self.intruders if p is not None]
        if heard:
            self.metrics.observe_intruders(poses, np.array(heard))
        self.history.add(t, poses)
        if self.intruders:        # an intruder not yet heard: NaN (not drawn)
            self.intruder_history.add(t, np.array([p or (np.nan,) * 3 for p in self.intruders]))
        pos, head = goal_errors(poses, self.goals)
        self.records.sample(t, poses, pos, head)

    def status(self):
        pos, head = self.metrics.final if self.metrics.final else (np.array([]), np.array([]))
        return {'t': self.run_time(), 'started': self.t0 is not None,
                'converged_robots': int(within_tolerance(pos, head).sum()),
                'num_robots': len(self.robots),
                'min_separation': float(self.metrics.min_separation[0]),
                'collisions': len(self.metrics.collision_pairs[0]),
                'lost': sorted(self.liveness.lost),
                'lost_events': self.lost_events,
                'duplicate_ids': sorted(self.duplicates), 'finished': self.finished,
                'poses': [r.pose for r in self.robots]}

    def watch(self):
        """Report robots gone silent for lost_after seconds, and back (liveness.Liveness)."""
        changes = self.liveness.watch(self.seconds())
        for i, change in changes:
            if change == 'lost':
                self.get_logger().error(f'robot {i} lost: not heard from for '
                                        f"{self.own['lost_after']:g} s")
            else:
                self.get_logger().info(f'robot {i} heard again')
            self.lost_events.append([self.run_time(), i, change])
        if changes:
            self.records.write_status(self.status())

    def report(self):
        for i in range(len(self.robots)):
            topic = robot_topic(i, POSE)
            if self.count_publishers(topic) > 1 and i not in self.duplicates:
                self.get_logger().error(f'two publishers on {topic}: duplicate robot_id {i}')
                self.duplicates.add(i)
        status = self.status()
        self.records.write_status(status)
        msg = String(data=json.dumps(status))
        self.status_pub.publish(msg)
        self.record(STATUS, msg)
        self.report_health(status)
        if self.t0 is not None:
            self.get_logger().info(
                f"progress t = {status['t']:.1f} s, at goal {status['converged_robots']}/"
                f"{status['num_robots']}, min separation {status['min_separation']:.3f} m, "
                f"collisions {status['collisions']}, lost {status['lost']}")

    def report_health(self, status):
        """Publish the run's health on /diagnostics (levels: health.supervisor_level)."""
        level, message = health.supervisor_level(status, self.elapsed(self.created),
                                                 self.own['start_timeout'])
        values = [('started', str(status['started'])), ('t [s]', f"{status['t']:.2f}"),
                  ('at goal', f"{status['converged_robots']}/{status['num_robots']}"),
                  ('min separation [m]', f"{status['min_separation']:.3f}"),
                  ('collisions', str(status['collisions'])), ('lost', str(status['lost'])),
                  ('finished', str(status['finished']))]
        self.health_pub.publish(diagnostic_array(self.get_clock().now().to_msg(), [
            (level, 'formation_control: supervisor', message,
             self.get_fully_qualified_name(), values)]))

    def publish_markers(self):
        poses = [r.pose for r in self.robots]
        stamp = self.get_clock().now().to_msg()
        msg = team_markers(poses, self.goals, self.cfg.sensing_radius, stamp, self.cfg.body)
        self.markers_sent += 1
        if self.obstacles is not None and self.markers_sent % 5 == 1:   # RViz keeps them
            msg.markers.append(obstacle_marker(self.obstacles, stamp))
        self.marker_pub.publish(msg)
        self.record(MARKERS, msg)

    # -- the end -------------------------------------------------------------------------
    def summary(self, end):
        cfg = self.cfg
        return {**self.metrics.summary(), 'controller': cfg.controller, 'seed': cfg.seed,
                'num_robots': cfg.num_robots, 'duration': cfg.duration,
                'lost_robots': sorted(self.liveness.lost), 'lost_events': self.lost_events,
                'duplicate_ids': sorted(self.duplicates),
                'formation': cfg.formation, 'started': self.t0 is not None,
                't_end': self.run_time(), 'end': end, 'map': cfg.map or None,
                'written_by': 'supervisor'}

    def finish(self, end):
        """
        End the run (``end``: why): the verdict first, then the figures.

        summary.json and status.json are written and the verdict logged before the bag's
        parts are merged and any figure is drawn, each with a line every 5 s while it lasts;
        the exit status carries the verdict (run_summary.exit_status).
        """
        if self.finished:
            return
        self.finished = True
        summary = self.summary(end)
        self.records.write_summary(summary)
        self.records.write_status(self.status())
        self.exit_status = exit_status(summary)
        self.get_logger().info(f'{end}: {verdict(summary)}; {self.records.folder}')
        self.say_while('closing the bag (merging its parts)', 'bag closed', self.records.close)
        t, poses = self.history.arrays()
        if len(t):
            self.draw_figures(summary, t, poses)

    def draw_figures(self, summary, t, poses):
        """Draw the figures (sim.figures), saying every 5 s that it still does."""
        intruders = self.intruder_history.arrays()[1] if self.intruders else None
        title = f"distributed, {summary['controller']}, N = {summary['num_robots']}"

        def draw():
            from ..sim import figures  # matplotlib: imported only where figures are drawn
            figures.write_all(self.records.folder, t, poses, self.goals, title,
                              self.obstacles, intruders, self.cfg.safety_margin, self.cfg.body)
        self.say_while('drawing the figures', 'figures written', draw)

    def say_while(self, doing, done, work):
        """
        Run ``work()`` in a thread; log ``doing``, a line every 5 s while it runs, then ``done``.

        An OSError or ValueError of ``work`` is logged, not raised: the records are written.
        """
        log = self.get_logger()
        log.info(doing)
        failed = []

        def guarded():
            try:
                work()
            except (OSError, ValueError) as exc:
                failed.append(exc)
        started = time.monotonic()
        worker = threading.Thread(target=guarded, name=done, daemon=True)
        worker.start()
        worker.join(PROGRESS_EVERY)
        while worker.is_alive():
            log.info(f'still {doing} ({time.monotonic() - started:.0f} s)')
            worker.join(PROGRESS_EVERY)
        if failed:
            log.error(f'{doing}: failed: {failed[0]}')
        else:
            log.info(f'{done} in {time.monotonic() - started:.1f} s')


def main(args=None):
    nodes = []

    def make():
        nodes.append(SupervisorNode())
        return nodes

    run('formation-supervisor', make, args, done=lambda: nodes[0].finished,
        at_exit=lambda reason: nodes[0].finish(f'stopped by {reason}'))
    return nodes[0].exit_status


if __name__ == '__main__':
    import sys
    from .cli import supervisor
    sys.exit(supervisor())
