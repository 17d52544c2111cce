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

It publishes each robot's goal (the formation; with a formation_path the slots where it
ends, and the path on /formation/path), records what the team does, and reports
convergence, minimum separation, collisions, robots gone silent and a moving formation's
slot errors.

    ros2 run formation_control supervisor --ros-args -p out_dir:=run_out \
        --params-file config/formation.yaml            # or: formation-supervisor --ros-args ...

The formation can be changed at run time through its parameters (formation,
formation_radius, formation_spacing, formation_poses, formation_path, formation_speed), e.g.
with `ros2 param set /supervisor formation line`: the goals are re-published and the team
re-forms; a new path starts at once, from where the team is.
"""
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose2D
from nav_msgs.msg import OccupancyGrid, Odometry
import numpy as np
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rclpy.time import Time
from std_msgs.msg import Float64MultiArray
from visualization_msgs.msg import MarkerArray

from .formation_goals import FORMATION_PARAMS, FormationGoals
from .last_heard import LastHeard
from .liveness import Liveness
from .markers import MarkerFeed
from .status_report import ENDPOINT_LINGER, StatusReport
from .team_sampler import TeamSampler
from .. import ros_params
from ..records import run_summary
from ..records.run_records import default_run_folder, RunRecords
from ..records.slow_work import say_while
from ..spinning import run
from ..wire import (DIAGNOSTICS, DIAGNOSTICS_PERIOD, DIAGNOSTICS_QOS, drive_qos,
                    intruder_topic, MAP, map_message, MAP_QOS, MARKERS, ODOM, odometry_pose,
                    POSE, pose_is_finite, POSE_QOS, recorded_topics, robot_topic, TELEMETRY,
                    telemetry_is_valid, telemetry_qos, TELEMETRY_TOPIC, VIEW_QOS)
from ...core import occupancy_map, params
from ...core.param_tables import NODE_LAYERS, SUPERVISOR_TABLE


class SupervisorNode(Node):
    """
    The supervisor: its goals (FormationGoals), samples (TeamSampler), status (StatusReport).

    Its own parameters are SUPERVISOR_TABLE's, besides the layers it uses (NODE_LAYERS).
    """

    def __init__(self):
        super().__init__('supervisor')
        values = ros_params.declare(self, NODE_LAYERS['supervisor'], dynamic=FORMATION_PARAMS)
        self.settings = ros_params.declare(self, SUPERVISOR_TABLE)
        self.cfg = cfg = params.validate(values)
        n = cfg.num_robots
        self.heard = LastHeard(n, cfg.intruders)
        self.records = RunRecords(self.settings['out_dir'] or default_run_folder(), n,
                                  recorded_topics(n, cfg.intruders), cfg.body)
        obstacles = occupancy_map.of_config(cfg)
        self.formation = FormationGoals(self, cfg, self.record)
        self.sampler = TeamSampler(cfg, self.formation.goals, obstacles, self.records,
                                   self.settings['record_rate_hz'], self.formation.path)
        if obstacles is not None:       # latched: every agent, late or not, takes it in
            self.map_pub = self.create_publisher(OccupancyGrid, MAP, MAP_QOS)
            grid = map_message(obstacles, self.get_clock().now().to_msg())
            self.map_pub.publish(grid)
            self.record(MAP, grid)
        self._subscribe(n)
        self.markers = MarkerFeed(self.create_publisher(MarkerArray, MARKERS, VIEW_QOS),
                                  obstacles, cfg.sensing_radius, cfg.body)
        self.report = StatusReport(self, self.record, self.settings['start_timeout'])
        self.add_on_set_parameters_callback(self.formation.check)
        self.add_post_set_parameters_callback(self.apply_formation)
        self.t0 = None               # when the goals first went out
        self.created = self.get_clock().now()
        self.liveness = Liveness(n, self.settings['lost_after'])
        self.finished = False
        self.exit_status = 0         # set with the verdict (run_summary.exit_status)
        self.create_timer(1.0 / self.settings['record_rate_hz'], self.sample)
        self.create_timer(DIAGNOSTICS_PERIOD, self.publish_status)
        self.create_timer(self.settings['lost_after'] / 5, self.watch)
        self.create_timer(0.2, self.publish_markers)
        self.get_logger().info(f'{n} robots, formation {cfg.formation}, recording to '
                               f'{self.records.folder}')

    def _subscribe(self, n):
        """Subscribe to the robots' poses and telemetry, the intruders, every /diagnostics."""
        for k in range(self.cfg.intruders):
            self.create_subscription(Pose2D, intruder_topic(k),
                                     lambda m, k=k: self.on_intruder(k, m), POSE_QOS)
        for i in range(n):
            self.create_subscription(Pose2D, robot_topic(i, POSE),
                                     lambda m, i=i: self.on_pose(i, m), POSE_QOS)
            self.create_subscription(Float64MultiArray, robot_topic(i, TELEMETRY_TOPIC),
                                     lambda m, i=i: self.on_telemetry(i, m),
                                     telemetry_qos(self.cfg))
            if self.cfg.lockstep:     # the records are sampled on the world's steps
                self.create_subscription(Odometry, robot_topic(i, ODOM),
                                         lambda m, i=i: self.on_odometry(i, m),
                                         drive_qos(self.cfg))
        self.create_subscription(DiagnosticArray, DIAGNOSTICS,       # every node's, recorded
                                 lambda m: self.record(DIAGNOSTICS, m), DIAGNOSTICS_QOS)

    # -- time ----------------------------------------------------------------------------
    def elapsed(self, since):
        return (self.get_clock().now() - since).nanoseconds * 1e-9

    def run_time(self):
        """Seconds since the goals went out (0 before); lockstep: to the last step."""
        if self.cfg.lockstep and self.t0:
            return (self.sampler.last_step - self.t0.nanoseconds) * 1e-9
        return self.elapsed(self.t0) if self.t0 else 0.0

    def now_ns(self):
        return self.get_clock().now().nanoseconds

    def seconds(self):
        return self.now_ns() * 1e-9

    def record(self, topic, msg):
        self.records.bag_write(topic, serialize_message(msg), self.now_ns())

    # -- goals ---------------------------------------------------------------------------
    def begin(self, t0):
        """Start the run at ``t0``: the goals go out, and silence counts from then."""
        self.t0 = t0
        self.liveness.start(self.seconds())
        self.formation.publish(t0)

    def apply_formation(self, changed):
        started = self.t0 is not None
        if not self.formation.apply(changed, self.run_time() if started
                                    else self.cfg.formation_start):
            return
        self.cfg = self.formation.cfg
        self.sampler.set_goals(self.formation.goals, self.formation.path)
        moving = ', the path from where the team is' if self.formation.path else ''
        self.get_logger().info(f'new formation {self.cfg.formation}: goals re-published'
                               f'{moving}')
        if started:
            self.formation.publish(self.t0)

    # -- messages in ---------------------------------------------------------------------
    def on_pose(self, i, msg):
        self.record(robot_topic(i, POSE), msg)
        if not pose_is_finite(msg):
            return
        self.heard.poses[i] = (msg.x, msg.y, msg.theta)
        self.liveness.heard(i, self.seconds())

    def on_intruder(self, k, msg):
        self.record(intruder_topic(k), msg)
        if pose_is_finite(msg):
            self.heard.intruders[k] = (msg.x, msg.y, msg.theta)

    def on_telemetry(self, i, msg):
        self.record(robot_topic(i, TELEMETRY_TOPIC), msg)
        if not telemetry_is_valid(msg):
            return
        self.heard.telemetry[i] = msg.data
        data = dict(zip(TELEMETRY, msg.data))
        self.sampler.metrics.bound(np.array(data['phi']), np.array([data['v'], data['omega']]))

    def on_odometry(self, i, msg):
        """
        Lockstep: collect the world's odometry of one step; a complete step is sampled.

        The first complete step sends the goals (the world waits for every robot's command,
        which waits for its goal: the run starts at that step); then the first step at or
        after each 1 / record_rate_hz is sampled.
        """
        pose = odometry_pose(msg)
        stamp = Time.from_msg(msg.header.stamp).nanoseconds
        if pose is None or not self.sampler.odometry(i, pose, stamp) or self.finished:
            return
        if self.t0 is None:
            self.begin(Time(nanoseconds=int(stamp), clock_type=self.get_clock().clock_type))
            return
        due = self.sampler.step_due(self.t0.nanoseconds)
        if due is not None:
            self.take_sample(*due)

    # -- periodic work -------------------------------------------------------------------
    def sample(self):
        if self.finished or self.cfg.lockstep:      # lockstep: sampled on the steps
            return
        if self.t0 is None:
            if self.heard.ready() or self.elapsed(self.created) > self.settings['start_timeout']:
                if not self.heard.ready():
                    self.get_logger().warn('not every agent hears every other; starting anyway')
                self.begin(self.get_clock().now())
            return
        poses = self.heard.team()
        if poses is not None:
            self.take_sample(self.elapsed(self.t0), poses)

    def take_sample(self, t, poses):
        """
        Record the team at run time ``t``.

        The run is over at ``duration``, or (settle_time > 0) once every robot has held its
        goal for settle_time: the end is 'converged'.
        """
        if t >= self.cfg.duration:
            self.finish('completed')
            return
        stamped = None if self.cfg.lockstep else self.heard.stamped(self.t0.nanoseconds * 1e-9)
        self.sampler.take(t, poses, self.heard.intruders, stamped)
        wait = self.cfg.settle_time
        if wait > 0.0 and self.sampler.metrics.settled(t, wait):
            self.finish('converged')

    def status(self):
        return self.report.status(self.run_time(), self.t0 is not None, self.finished,
                                  self.sampler.metrics, self.liveness, self.heard.poses)

    def watch(self):
        """Report robots gone silent for lost_after seconds, and back (liveness.Liveness)."""
        changes = self.liveness.watch(self.seconds(), self.run_time())
        for i, change in changes:
            if change == 'lost':
                self.get_logger().error(f'robot {i} lost: not heard from for '
                                        f"{self.settings['lost_after']:g} s")
            else:
                self.get_logger().info(f'robot {i} heard again')
        if changes:
            self.records.write_status(self.status())

    def publish_status(self):
        """Publish the status on /formation_status, status.json and /diagnostics; log a line."""
        self.report.find_duplicates(self.cfg.num_robots,
                                    self.liveness.silent_since(self.seconds() - ENDPOINT_LINGER))
        status = self.status()
        self.records.write_status(status)
        self.report.publish(status, self.elapsed(self.created))

    def publish_markers(self):
        moving = None
        if self.formation.path is not None:
            path, offsets = self.formation.path
            moving = (path.polyline(0.5), path.slots(self.run_time(), offsets)[0])
        msg = self.markers.publish(self.heard.poses, self.formation.goals,
                                   self.get_clock().now().to_msg(), moving)
        self.record(MARKERS, msg)

    # -- the end -------------------------------------------------------------------------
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
        status = self.status()
        summary = run_summary.of_run(self.sampler.measures(), self.cfg, status, end)
        self.records.write_summary(summary)
        self.records.write_status(status)
        self.exit_status = run_summary.exit_status(summary)
        log = self.get_logger()
        log.info(f'{end}: {run_summary.verdict(summary)}; {self.records.folder}')
        say_while(log, 'closing the bag (merging its parts)', 'bag closed', self.records.close)
        t, poses = self.sampler.history.arrays()
        if len(t):
            self.draw_figures(summary, t, poses)

    def draw_figures(self, summary, t, poses):
        """Draw the figures (sim.figures), saying every 5 s that it still does."""
        sampler, cfg = self.sampler, self.cfg
        intruders = sampler.intruder_history.arrays()[1] if self.heard.intruders else None
        title = f"distributed, {summary['controller']}, N = {summary['num_robots']}"

        def draw():
            from ...sim import figures  # matplotlib: imported only where figures are drawn
            figures.write_all(self.records.folder, t, poses, self.formation.goals, title,
                              sampler.metrics.obstacles, intruders, cfg.safety_margin, cfg.body,
                              sampler.trace(t, summary.get('formation_error')))
        say_while(self.get_logger(), 'drawing the figures', 'figures written', draw)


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
    from ..entry_points import supervisor
    sys.exit(supervisor())
