"""The agent node: one robot. It integrates its own bicycle dynamics, runs its local law on
the neighbours it senses within R, and publishes its pose on /robot_<i>/pose.

    ros2 run formation_control agent --ros-args -r __ns:=/robot_3 -p robot_id:=3 \
        --params-file config/formation.yaml          # or: formation-agent --ros-args ...
"""
import collections
import math
import random
import time

import numpy as np
from geometry_msgs.msg import Pose2D
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray

from . import params, ros_params, scenario
from .control_loop import ControlLoop
from .neighbours import from_list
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


class Peer:
    """What the agent last heard of another robot."""

    __slots__ = ("pose", "heard_at", "goal", "s_goal")

    def __init__(self):
        self.pose = None
        self.heard_at = None
        self.goal = None
        self.s_goal = math.inf


class AgentNode(Node):
    def __init__(self, **node_options):
        """``node_options`` go to rclpy's Node (namespace, parameter_overrides, cli_args):
        an agent group runs several agents in one process this way."""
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
        self.peers = {j: Peer() for j in range(self.cfg.num_robots) if j != self.robot_id}
        for j in self.peers:
            self.create_subscription(Pose2D, f"/robot_{j}/pose",
                                     lambda m, j=j: self.on_peer_pose(j, m), POSE_QOS)
            self.create_subscription(Pose2D, f"/robot_{j}/goal",
                                     lambda m, j=j: self.on_peer_goal(j, m), GOAL_QOS)
        self.rejected = 0                  # neighbour poses rejected as not finite or absurd
        self.delayed = collections.deque()  # (release time [ns], j, pose) with debug_delay
        self.rng = random.Random(self.robot_id)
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

    # -- messages in ---------------------------------------------------------------------
    def on_goal(self, msg):
        if not pose_is_finite(msg):
            self.get_logger().error(f"goal ({msg.x}, {msg.y}, {msg.theta}) rejected: not finite "
                                    "or |value| > 1e6; keeping the previous goal")
            return
        goal = np.array([[msg.x, msg.y, msg.theta]])
        if self.loop.goals is not None and np.array_equal(goal, self.loop.goals):
            return
        self.loop.set_goals(goal, self._known_goals(goal))
        if self.t0 is None:
            self.t0 = self.get_clock().now()
        self.get_logger().info(f"goal ({msg.x:.3f}, {msg.y:.3f}, {msg.theta:.3f})")
        self._log_plan()
        self._update_goal_distances()

    def on_peer_pose(self, j, msg):
        """Keep the newest good pose of robot j; a bad one is counted, warned about at most
        once a second, and leaves the last good view in place."""
        if not pose_is_finite(msg):
            self.rejected += 1
            self.get_logger().warn(
                f"pose of robot {j} ({msg.x}, {msg.y}, {msg.theta}) ignored: not finite or "
                f"|value| > 1e6 ({self.rejected} ignored so far)", throttle_duration_sec=1.0)
            return
        if self.cfg.debug_drop_fraction and self.rng.random() < self.cfg.debug_drop_fraction:
            return
        now = self.get_clock().now().nanoseconds
        pose = (msg.x, msg.y, msg.theta)
        if self.cfg.debug_delay:
            self.delayed.append((now + int(self.cfg.debug_delay * 1e9), j, pose))
        else:
            self._heard(j, pose, now)

    def _heard(self, j, pose, now_ns):
        peer = self.peers[j]
        peer.pose, peer.heard_at = pose, now_ns

    def sensed(self, now_ns):
        """(id, x, y, theta, s_f) of every neighbour heard within peer_timeout."""
        while self.delayed and self.delayed[0][0] <= now_ns:
            _, j, pose = self.delayed.popleft()
            self._heard(j, pose, now_ns)
        horizon = now_ns - int(self.cfg.peer_timeout * 1e9)
        return [(j, *p.pose, p.s_goal) for j, p in self.peers.items()
                if p.pose is not None and p.heard_at >= horizon]

    def on_peer_goal(self, j, msg):
        if not pose_is_finite(msg) or self.peers[j].goal == (msg.x, msg.y):
            return
        self.peers[j].goal = (msg.x, msg.y)
        self._update_goal_distances()
        if self.loop.goals is not None:
            self.loop.set_known_goals(self._known_goals(self.loop.goals))
            self._log_plan()

    def _log_plan(self):
        plan = self.loop.law.plan()
        if plan and plan != self.last_plan:
            self.get_logger().info(plan)
        self.last_plan = plan

    def _known_goals(self, own):
        """Own goal position and every peer goal heard so far: (M, 2)."""
        peers = [p.goal for p in self.peers.values() if p.goal is not None]
        return np.array([tuple(own[0, :2])] + peers, dtype=float)

    def _update_goal_distances(self):
        """s_f = ||p_if - p_jf||^2 / 2 for every peer whose goal is known (SPEC S2)."""
        if self.loop.goals is None:
            return
        gx, gy = self.loop.goals[0, :2]
        for peer in self.peers.values():
            if peer.goal is not None:
                peer.s_goal = 0.5 * ((gx - peer.goal[0]) ** 2 + (gy - peer.goal[1]) ** 2)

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
        t = 0.0 if self.t0 is None else (now - self.t0).nanoseconds * 1e-9
        heard = self.sensed(now.nanoseconds)
        u = self.loop.control(t, from_list(pose[:2], heard, self.cfg.sensing_radius))
        law = self.loop.law
        for when, _, old, new in law.events:
            self.get_logger().info(f"t = {when:.2f} s: mode {old} -> {new}")
        law.events.clear()
        self.telemetry_pub.publish(Float64MultiArray(data=[
            t, *map(float, pose), float(self.loop.steering[0]), float(u[0, 0]), float(u[0, 1]),
            float(len(heard)), time.time(), float(-1 if law.mode is None else law.mode[0]),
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
