"""The agent node: one robot. It integrates its own bicycle dynamics, runs its local law on
the neighbours it senses within R, and publishes its pose on /robot_<i>/pose.

    ros2 run formation_control agent --ros-args -r __ns:=/robot_3 -p robot_id:=3 \
        --params-file config/formation.yaml          # or: formation-agent --ros-args ...
"""
import math
import time

import numpy as np
from geometry_msgs.msg import Pose2D
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from . import params, ros_params, scenario
from .control_loop import ControlLoop
from .peer_table import PeerTable
from .qos import GOAL_QOS, POSE_QOS
from .spinning import run

AGENT_TABLE = (
    params.Param("robot_id", 0, int, "this robot's id i (topics /robot_<i>/...)", 0, 4095),
    params.Param("initial_pose", [], list,
                 "[x, y, theta] at start; empty: robot_id's pose in the seeded scenario (S5)"),
)
MAX_HOLD = 10        # control periods: the longest interval one held input is integrated over
# telemetry layout, std_msgs/Float64MultiArray on <ns>/telemetry
TELEMETRY = ("t", "x", "y", "theta", "phi", "v", "omega", "peers_heard", "send_time", "mode",
             "yields")


def pose_is_finite(msg, limit=1e6):
    return all(math.isfinite(v) and abs(v) <= limit for v in (msg.x, msg.y, msg.theta))


def make_table(cfg, seed):
    """The peer table of one process, with the configuration's fault injection."""
    return PeerTable(cfg.num_robots, cfg.peer_timeout, cfg.debug_drop_fraction, cfg.debug_delay,
                     seed)


class TableFeed:
    """Subscriptions of ``node`` that feed ``table`` the pose and goal of each robot in
    ``remote`` (those of other processes), one subscription per topic for the whole process.
    A bad message is counted, warned about at most once a second, and leaves the last good
    view in place."""

    def __init__(self, node, table, remote):
        self.node, self.table = node, table
        self.rejected = 0
        for j in remote:
            node.create_subscription(Pose2D, f"/robot_{j}/pose",
                                     lambda m, j=j: self.on_pose(j, m), POSE_QOS)
            node.create_subscription(Pose2D, f"/robot_{j}/goal",
                                     lambda m, j=j: self.on_goal(j, m), GOAL_QOS)

    def on_pose(self, j, msg):
        if self._bad("pose", j, msg):
            return
        self.table.hear_pose(j, (msg.x, msg.y, msg.theta),
                             self.node.get_clock().now().nanoseconds)

    def on_goal(self, j, msg):
        if not self._bad("goal", j, msg):
            self.table.hear_goal(j, (msg.x, msg.y, msg.theta))

    def _bad(self, what, j, msg):
        if pose_is_finite(msg):
            return False
        self.rejected += 1
        self.node.get_logger().warn(
            f"{what} of robot {j} ({msg.x}, {msg.y}, {msg.theta}) ignored: not finite or "
            f"|value| > 1e6 ({self.rejected} ignored so far)", throttle_duration_sec=1.0)
        return True


class AgentNode(Node):
    def __init__(self, table=None, **node_options):
        """``node_options`` go to rclpy's Node (namespace, parameter_overrides, cli_args).
        ``table``: the PeerTable of an agent group, fed by the group (agent_group); by
        default the agent has its own and subscribes to every other robot itself."""
        super().__init__("agent", **node_options)
        values = ros_params.declare(self, params.TABLE)
        own = ros_params.declare(self, AGENT_TABLE)
        self.cfg = params.validate(values)
        self.robot_id = own["robot_id"]
        if self.robot_id >= self.cfg.num_robots:
            raise params.ConfigError(f"parameter 'robot_id' = {self.robot_id} is invalid: allowed "
                                     f"0 .. num_robots - 1 = {self.cfg.num_robots - 1}")
        if self.cfg.model != "car":
            raise params.ConfigError(f"parameter 'model' = {self.cfg.model!r} is invalid for an "
                                     "agent node: allowed car")
        self.loop = ControlLoop(self.cfg, [self._initial_pose(own.get("initial_pose", []))],
                                ids=[self.robot_id])
        prefix = "" if self.get_namespace() != "/" else f"robot_{self.robot_id}/"
        self.pose_pub = self.create_publisher(Pose2D, prefix + "pose", POSE_QOS)
        self.telemetry_pub = self.create_publisher(Float64MultiArray, prefix + "telemetry",
                                                   POSE_QOS)
        self.create_subscription(Pose2D, prefix + "goal", self.on_goal, GOAL_QOS)
        if table is None:
            table = make_table(self.cfg, self.robot_id)
            TableFeed(self, table, [j for j in range(self.cfg.num_robots) if j != self.robot_id])
        self.table = table
        table.goal_listeners.append(self.on_goal_change)
        self.replan_due = False
        self.t0 = None
        self.last_plan = ""
        self.last_tick = None
        self.last_u = np.zeros((1, 2))
        self.create_timer(self.cfg.period, self.tick)
        x, y, th = self.loop.poses[0]
        self.get_logger().info(
            f"robot {self.robot_id} at ({x:.3f}, {y:.3f}, {th:.3f}), controller "
            f"{self.cfg.controller}, {self.cfg.rate_hz:g} Hz, R = {self.cfg.sensing_radius:g} m; "
            "waiting for a goal")

    def _initial_pose(self, given):
        if not given:
            return scenario.from_config(self.cfg)[self.robot_id]
        if len(given) != 3 or not all(math.isfinite(v) for v in given):
            raise params.ConfigError(f"parameter 'initial_pose' = {given} is invalid: allowed "
                                     "[x, y, theta], three finite numbers")
        return given

    # -- goals -----------------------------------------------------------------------------
    def on_goal(self, msg):
        if not pose_is_finite(msg):
            self.get_logger().error(f"goal ({msg.x}, {msg.y}, {msg.theta}) rejected: not finite "
                                    "or |value| > 1e6; keeping the previous goal")
            return
        self.table.hear_goal(self.robot_id, (msg.x, msg.y, msg.theta))

    def on_goal_change(self, j):
        """Robot j's goal changed: a new own goal applies at once; another robot's goal
        changes the docking path (S4.3), replanned at the next tick."""
        if j != self.robot_id:
            self.replan_due = self.loop.goals is not None
            return
        goal = self.table.goals[j]
        self.loop.set_goals(goal[None], self.table.known_goals(j))
        if self.t0 is None:
            self.t0 = self.get_clock().now()
        self.get_logger().info(f"goal ({goal[0]:.3f}, {goal[1]:.3f}, {goal[2]:.3f})")
        self._log_plan()

    def _log_plan(self):
        plan = self.loop.law.plan()
        if plan and plan != self.last_plan:
            self.get_logger().info(plan)
        self.last_plan = plan

    # -- the control step ----------------------------------------------------------------
    def tick(self):
        """Publish the pose at this sample, compute the input from what is sensed, and hold it
        until the next tick: the dynamics follow the node clock (use_sim_time honoured)."""
        now = self.get_clock().now()
        held = self.held_interval(now)
        if held > 0.0:
            self.loop.advance(self.last_u, held)
        pose = self.loop.poses[0]
        self.pose_pub.publish(Pose2D(x=float(pose[0]), y=float(pose[1]), theta=float(pose[2])))
        self.table.put(self.robot_id, pose, now.nanoseconds)
        t = 0.0 if self.t0 is None else (now - self.t0).nanoseconds * 1e-9
        nbrs, heard = self.table.neighbours(self.robot_id, pose[:2], now.nanoseconds,
                                            self.cfg.sensing_radius)
        if self.replan_due:
            self.loop.set_known_goals(self.table.known_goals(self.robot_id))
            self._log_plan()
            self.replan_due = False
        u = self.loop.control(t, nbrs)
        law = self.loop.law
        for when, _, old, new in law.events:
            self.get_logger().info(f"t = {when:.2f} s: mode {old} -> {new}")
        law.events.clear()
        self.telemetry_pub.publish(Float64MultiArray(data=[
            t, *map(float, pose), float(self.loop.steering[0]), float(u[0, 0]), float(u[0, 1]),
            float(heard), time.time(), float(-1 if law.mode is None else law.mode[0]),
            float(law.stats().get("yields", 0))]))
        self.last_u = u

    def held_interval(self, now):
        """Seconds since the last tick; a stall longer than MAX_HOLD periods is cut short."""
        last, self.last_tick = self.last_tick, now
        if last is None:
            return 0.0
        dt = (now - last).nanoseconds * 1e-9
        limit = MAX_HOLD * self.cfg.period
        if dt > limit:
            self.get_logger().warn(f"control tick {dt * 1e3:.0f} ms late: holding the input "
                                   f"for {limit * 1e3:.0f} ms only", throttle_duration_sec=1.0)
        return min(max(dt, 0.0), limit)


def main(args=None):
    run("formation-agent", lambda: [AgentNode()], args)


if __name__ == "__main__":
    main()
