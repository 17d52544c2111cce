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
The agents of one process, stepped together.

One ControlLoop over their robots (one vectorised law call per tick, not one per agent),
sensing from the process's PeerTable, on one timer. An agent process is a team of one; an
agent group a team of K (math S7).

Each agent stays its own node, namespace and topics: the team publishes every robot's pose
and telemetry through that robot's node and logs through its logger.
"""
import math

from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
from rclpy.clock import ClockType
from rclpy.time import Time

from . import plant
from .table_feed import TableFeed
from .team_reports import TeamReports
from ..wire import (DIAGNOSTICS_PERIOD, drive_qos, GOAL, intruder_topic, MAP, map_from_message,
                    MAP_QOS, ODOM, PATH, path_from_message, PATH_QOS, POSE, robot_topic)
from ...control.loop import ControlLoop
from ...core import occupancy_map, params
from ...core.formation_path import FormationPath
from ...core.peer_table import NEVER, PeerTable


def start(clock_node, agents):
    """
    Start the team of ``agents`` (AgentNode).

    Its peer table is fed by subscriptions of ``clock_node`` to the robots outside the team
    and of each agent to its own goal.
    """
    cfg = agents[0].cfg
    local = [a.robot_id for a in agents]
    accel, decel = cfg.acceleration_limits
    car = ((cfg.max_curvature, max(accel, decel))
           if math.isfinite(decel) else None)      # neighbours' speeds for the braking filter
    table = PeerTable(cfg.num_robots + cfg.intruders, cfg.peer_timeout, cfg.debug_drop_fraction,
                      cfg.debug_delay, local[0], first_intruder=cfg.num_robots, car=car)
    feed = TableFeed(clock_node, table)
    for j in sorted(set(range(cfg.num_robots)) - set(local)):
        if cfg.lockstep:
            feed.odometry(j, robot_topic(j, ODOM), drive_qos(cfg))
        else:
            feed.pose(j, robot_topic(j, POSE))
        feed.goal(j, robot_topic(j, GOAL))
    for k in range(cfg.intruders):        # sensed like a robot, never yielding (math S4.5)
        feed.pose(cfg.num_robots + k, intruder_topic(k))
    for agent in agents:
        TableFeed(agent, table).goal(agent.robot_id, agent.topic(GOAL))
    team = LocalTeam(clock_node, agents, table)
    feed.listeners.append(team.step_if_complete)
    return team


class LocalTeam:
    """K agents on one timer of ``clock_node``, sensing from ``table``."""

    def __init__(self, clock_node, agents, table):
        self.cfg = agents[0].cfg
        for agent in agents[1:]:
            if agent.cfg != self.cfg:
                raise params.ConfigError(
                    f"robot {agent.robot_id}'s parameters differ from robot "
                    f"{agents[0].robot_id}'s: allowed one parameter set per process")
        self.node, self.agents, self.table = clock_node, agents, table
        self.ids = np.array([a.robot_id for a in agents])
        self.row = {int(rid): k for k, rid in enumerate(self.ids)}
        obstacles = occupancy_map.of_config(self.cfg)
        self.loop = ControlLoop(self.cfg, [a.initial_pose for a in agents], ids=self.ids,
                                obstacles=obstacles)
        self.plant = plant.make(clock_node, agents, self.loop)
        table.goal_listeners.append(self.on_goal_change)
        clock_node.create_subscription(OccupancyGrid, MAP, self.on_map, MAP_QOS)
        clock_node.create_subscription(Path, PATH, self.on_path, PATH_QOS)
        self.path = None                # /formation/path: (waypoints, speed, start [s])
        self.path_due = False           # a path (or its end) that waits for the goals
        self.replan_due = False
        self.goal_due = np.zeros(len(agents), dtype=bool)   # a goal that waits for a pose
        self.t0 = None
        self.last_step = NEVER          # the instant [ns] of the last step
        self.others = np.arange(len(table.poses)) < self.cfg.num_robots   # other processes'
        self.others[self.ids] = False
        # with the safety filter, a silent robot counts wherever it may have driven (S4.4)
        self.reach = self.cfg.gain_c if self.cfg.safety_on else 0.0
        if self.cfg.lockstep:
            self.plant.listeners.append(self.step_if_complete)
        else:
            clock_node.create_timer(self.cfg.period, self.tick)
        self.reports = TeamReports(agents, self.loop)
        clock_node.create_timer(DIAGNOSTICS_PERIOD, self.report_health)
        for agent in agents:
            x, y, th = agent.initial_pose
            agent.get_logger().info(
                f'robot {agent.robot_id} at ({x:.3f}, {y:.3f}, {th:.3f}), controller '
                f'{self.cfg.controller}, {self.cfg.rate_hz:g} Hz, R = '
                f'{self.cfg.sensing_radius:g} m; waiting for a goal')

    # -- goals ---------------------------------------------------------------------------
    def on_goal_change(self, j):
        """
        Apply a new goal of robot ``j``.

        A goal of one of the team's robots applies at once; any goal change changes the docking
        paths (math S4.3): the others are replanned at the next tick.
        """
        k = self.row.get(j)
        if self.path is not None:       # the goals give the shape: the slots move on
            self.path_due = True
        if k is None:
            self.replan_due = self.replan_due or bool(self.loop.has_goal.any())
            return
        if not self.plant.known[k]:
            self.goal_due[k] = True          # an external robot: applied at its first pose
            return
        rows = np.arange(len(self.agents)) == k
        unreachable = self.loop.set_goals(self.table.goals[self.ids], self.table.known_goals(),
                                          rows)
        if j in unreachable:      # it still drives there; the safety filter keeps it clear
            self.agents[k].get_logger().error(f'robot {j}: {unreachable[j]} (map)')
        if self.t0 is None and not self.cfg.lockstep:
            self.t0 = self.node.get_clock().now()
        goal = self.table.goals[j]
        self.agents[k].get_logger().info(f'goal ({goal[0]:.3f}, {goal[1]:.3f}, {goal[2]:.3f})')
        self.reports.log_plans()

    def on_path(self, msg):
        """Take the supervisor's /formation/path (empty: fixed goals); a bad one: log."""
        try:
            self.path = path_from_message(msg)
        except params.ConfigError as exc:
            self.agents[0].get_logger().error(f'{PATH} ignored: {exc}')
            return
        self.path_due = True

    def follow_path(self):
        """
        Drive the path heard, once the run started and every own goal is known.

        Each robot's slot offset is its goal's, the slot where the path ends; its start is
        taken to the run's clock (t = 0 at the first goal). An empty path leaves the team
        with its goals as they are.
        """
        goals = self.table.goals[self.ids]
        if self.t0 is None or np.any(np.isnan(goals[:, 0])):
            return
        self.path_due = False
        if self.path is None:
            if self.loop.path is not None:
                self.loop.path = None
                self.loop.set_goals(goals, self.table.known_goals())
            return
        waypoints, speed, start = self.path
        try:
            path = FormationPath.of(waypoints, speed, start - self.t0.nanoseconds * 1e-9)
        except params.ConfigError as exc:
            self.agents[0].get_logger().error(f'{PATH} ignored: {exc}')
            return
        self.loop.set_path(path, path.offsets_of(goals), path.offsets_of(self.table.known_goals()))
        when = (f'from t = {path.start:.2f} s' if path.start >= 0.0 else
                f'under way since {-path.start:.2f} s before this agent took its goal')
        self.agents[0].get_logger().info(
            f'path of {path.length:.1f} m at {speed:.3g} m/s {when} (t = 0 at the first goal)')

    def on_map(self, msg):
        """Take the supervisor's map (/map) for the law and the safety filter; a bad one: log."""
        log = self.agents[0].get_logger()
        try:
            obstacles = map_from_message(msg)
        except params.ConfigError as exc:
            log.error(f'{MAP} ignored: {exc}')
            return
        self.loop.set_obstacles(obstacles)
        self.replan_due = self.replan_due or bool(self.loop.has_goal.any())
        rows, cols = obstacles.obstacle.shape
        log.info(f'map from {MAP}: {cols} x {rows} cells of {obstacles.resolution:g} m, '
                 f'{int(obstacles.obstacle.sum())} of them obstacles')

    # -- the control step ----------------------------------------------------------------
    def step_if_complete(self):
        """
        Lockstep: step once the world's odometry of one instant is in for every robot.

        The team's own robots and every other robot (the table), with every robot's goal
        known (the docking paths depend on them all): each step then uses the same data in
        every run, whatever the message timing.
        """
        stamp = self.plant.heard_at[0]
        if stamp <= self.last_step or np.any(self.plant.heard_at != stamp):
            return
        if np.any(self.table.heard_at[self.others] != stamp):
            return
        if np.any(np.isnan(self.table.goals[:, 0])):
            return
        self.tick(Time(nanoseconds=int(stamp), clock_type=ClockType.ROS_TIME))

    def tick(self, now=None):
        """
        Sample the plant, publish each current pose, compute the inputs, send them.

        The inputs come from what is sensed; the dynamics follow the node clock (use_sim_time).
        A robot without a current pose (an external one whose odometry went silent) publishes
        nothing and is sent zero velocity. A tick at the instant of the last step does
        nothing: a starved process runs its timer again before /clock moves, and stepping the
        law then would change its inputs with no time passing.
        """
        now = self.node.get_clock().now() if now is None else now
        now_ns = now.nanoseconds
        if now_ns == self.last_step:
            return
        self.last_step = now_ns
        self.reports.ticks.tick(now_ns * 1e-9)
        current = self.plant.sample(now)
        for k in np.flatnonzero(self.goal_due & self.plant.known):
            self.goal_due[k] = False
            self.on_goal_change(int(self.ids[k]))
        if self.t0 is None and self.cfg.lockstep:
            self.t0 = now                   # lockstep: the run starts at its first step
        if self.path_due:
            self.follow_path()
        poses, model = self.loop.poses, self.loop.model
        speeds = model.speed(self.loop.state) if model.inertia else [None] * len(poses)
        for agent, rid, pose, speed, ok in zip(self.agents, self.ids, poses, speeds, current):
            if ok:                           # a robot without a current pose is not reported
                agent.publish_pose(pose)
                self.table.put(rid, pose, now_ns, speed)
        t = 0.0 if self.t0 is None else (now - self.t0).nanoseconds * 1e-9
        nbrs, heard = self.table.neighbours(self.ids, poses[:, :2], now_ns,
                                            self.cfg.sensing_radius, self.reach)
        self.reports.sensed, self.reports.heard = nbrs, heard
        if self.replan_due:
            self.loop.set_known_goals(self.table.known_goals())
            self.reports.log_plans()
            self.replan_due = False
        u = self.loop.control(t, nbrs)
        self.reports.after_control(self.ids, self.row)
        self.reports.telemetry(t, poses, u, current, now.nanoseconds * 1e-9)
        self.plant.command(u, now)

    def report_health(self):
        """Publish each robot's health on /diagnostics (TeamReports.health)."""
        now = self.node.get_clock().now()
        self.reports.health(now, self.plant.odometry_age(now))

    def close(self):
        """Close the plant as the process stops: it says what went wrong, stops external robots."""
        self.plant.close()
