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
The wire contract of the distributed system, in one place.

Topic names, QoS profiles, the telemetry layout and the checks every received message
passes. Every robot's topics live under its namespace /robot_<i>: ``pose`` and
``telemetry`` (published by its agent), ``goal`` (published by the supervisor, latched);
an external robot's ``odom`` (in) and ``cmd_vel`` (out, TwistStamped).
The supervisor also publishes ``/formation/markers`` and ``/formation/status``, and with a
map ``/map`` (nav_msgs/OccupancyGrid, latched, frame ``map``), which every agent takes in.
A moving formation's centre path is ``/formation/path`` (nav_msgs/Path, latched, frame
``map``): its waypoints, each stamped with the time the centre passes it, the header with
the start; the goals are then the slots where it ends.
Every agent and the supervisor report their health on ``/diagnostics`` once a second
(diagnostic_msgs/DiagnosticArray, as ROS diagnostic tools read it; levels: health.py).
"""
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid, Path
import numpy as np
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.time import Time
from std_msgs.msg import Header

from ..core.formation_path import FormationPath
from ..core.occupancy_map import OccupancyMap
from ..core.params import ConfigError
from ..core.twist import yaw_from_quaternion

POSE, GOAL, TELEMETRY_TOPIC = 'pose', 'goal', 'telemetry'
ODOM, CMD_VEL = 'odom', 'cmd_vel'      # an external robot's (plant: external; the world node)
CLOCK = '/clock'
MARKERS = '/formation/markers'
STATUS = '/formation/status'
MAP = '/map'
PATH = '/formation/path'
MAP_FRAME = 'map'
DIAGNOSTICS = '/diagnostics'      # global by ROS convention, as diagnostic_updater's
DIAGNOSTICS_PERIOD = 1.0          # s between two reports of a node

# Poses, telemetry: a stream where only the newest sample matters (like sensor data):
# best effort, keep the last 5, volatile. Every pose publisher and subscriber uses it.
POSE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)

# Goals: latched, so an agent that starts (or restarts) late still gets its goal.
GOAL_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)

# The map: latched like map_server's (reliable, transient local, keep the last 1), so an agent
# that starts late still gets it.
MAP_QOS = GOAL_QOS

# A moving formation's path: latched like the goals, so a late agent still drives it.
PATH_QOS = GOAL_QOS

# Odometry and velocity commands: ROS's default profile, as nav2 and ros2_control use them
# (reliable, keep the last 10, volatile).
DRIVE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)

# Lockstep runs (parameter lockstep): odometry, commands and telemetry must all arrive, in
# order, or the run is not deterministic: reliable, keep all.
LOCKSTEP_QOS = QoSProfile(history=HistoryPolicy.KEEP_ALL,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)


def drive_qos(cfg):
    """Return the QoS of odometry and commands: DRIVE_QOS, or LOCKSTEP_QOS in lockstep."""
    return LOCKSTEP_QOS if cfg.lockstep else DRIVE_QOS


def telemetry_qos(cfg):
    """Return the QoS of telemetry: POSE_QOS, or LOCKSTEP_QOS in a lockstep run."""
    return LOCKSTEP_QOS if cfg.lockstep else POSE_QOS


# Markers and status: for viewers, the newest message only, reliable.
VIEW_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)

DIAGNOSTICS_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.VOLATILE)

# std_msgs/Float64MultiArray on /robot_<i>/telemetry, in this order: t the run's time [s];
# send_time the system time [s] of sending; pose_time the clock time [s] at which x, y,
# theta held (the control step's sample), last, so the older fields keep their places
TELEMETRY = ('t', 'x', 'y', 'theta', 'phi', 'v', 'omega', 'peers_heard', 'send_time', 'mode',
             'yields', 'pose_time')


def telemetry_values(fields):
    """Return ``fields`` ({name: number} for every name of TELEMETRY) in TELEMETRY's order."""
    missing = set(TELEMETRY) ^ set(fields)
    if missing:
        raise KeyError(f'telemetry fields {sorted(missing)} are missing or unknown')
    return [float(fields[name]) for name in TELEMETRY]


POSE_LIMIT = 1e6   # m, rad: a pose or goal with a larger |value| is rejected
BAD_POSE = f'not finite or |value| > {POSE_LIMIT:g}'


def robot_namespace(i):
    return f'/robot_{i}'


def intruder_namespace(k):
    return f'/intruder_{k}'


def intruder_topic(k):
    """Return the pose topic of intruder ``k``: a robot outside the team (/intruder_<k>/pose)."""
    return f'{intruder_namespace(k)}/{POSE}'


def robot_topic(i, name):
    """Return the absolute name of robot ``i``'s topic ``name`` (POSE, GOAL, TELEMETRY_TOPIC)."""
    return f'{robot_namespace(i)}/{name}'


def pose_is_finite(msg):
    """Tell whether a Pose2D's x, y and theta are finite and within POSE_LIMIT."""
    return all(math.isfinite(v) and abs(v) <= POSE_LIMIT for v in (msg.x, msg.y, msg.theta))


def odometry_pose(msg):
    """Return (x, y, yaw) of a nav_msgs/Odometry, or None if it is not finite and in range."""
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    values = (p.x, p.y, o.x, o.y, o.z, o.w)
    if not all(math.isfinite(v) and abs(v) <= POSE_LIMIT for v in values):
        return None
    if o.x * o.x + o.y * o.y + o.z * o.z + o.w * o.w < 1e-12:
        return None
    return p.x, p.y, float(yaw_from_quaternion(o.x, o.y, o.z, o.w))


def odometry_speed(msg):
    """Return a nav_msgs/Odometry's forward speed twist.linear.x [m/s], or None if not finite."""
    v = msg.twist.twist.linear.x
    return float(v) if math.isfinite(v) and abs(v) <= POSE_LIMIT else None


def twist_is_finite(msg):
    """Tell whether a TwistStamped's v and w_z are finite and within POSE_LIMIT."""
    t = msg.twist
    return all(math.isfinite(v) and abs(v) <= POSE_LIMIT for v in (t.linear.x, t.angular.z))


def telemetry_is_valid(msg):
    """Tell whether a Float64MultiArray has TELEMETRY's length and finite values only."""
    return len(msg.data) == len(TELEMETRY) and all(math.isfinite(v) for v in msg.data)


def map_message(occupancy_map, stamp):
    """Return the OccupancyGrid of an OccupancyMap: 100 for an obstacle cell, 0 for a free one."""
    data, width, height = occupancy_map.to_grid()
    x, y = occupancy_map.origin
    info = MapMetaData(map_load_time=stamp, resolution=occupancy_map.resolution, width=width,
                       height=height, origin=Pose(position=Point(x=float(x), y=float(y))))
    msg = OccupancyGrid(header=Header(frame_id=MAP_FRAME, stamp=stamp), info=info)
    msg.data = data.tolist()
    return msg


def map_from_message(msg):
    """Return the OccupancyMap of an OccupancyGrid; a bad or rotated grid is a ConfigError."""
    info, o = msg.info, msg.info.origin.orientation
    if abs(o.x) + abs(o.y) + abs(o.z) > 1e-9 or not math.isclose(abs(o.w), 1.0, abs_tol=1e-9):
        raise ConfigError(f'map grid: origin orientation ({o.x}, {o.y}, {o.z}, {o.w}) is '
                          'invalid: allowed no rotation')
    p = info.origin.position
    return OccupancyMap.from_grid(msg.data, info.width, info.height, info.resolution,
                                  (p.x, p.y))


def path_message(path, waypoints, stamp):
    """
    Return the nav_msgs/Path of a FormationPath through ``waypoints`` (K + 1, 2).

    ``stamp`` (builtin_interfaces/Time) the start, ``path.start`` on the path's clock. Each
    waypoint is stamped with the time the centre passes its nearest point of the smoothed
    path and turned to the heading there, so the last stamp less the first is the drive's
    duration: its length over its speed.
    """
    start = Time.from_msg(stamp)
    line = path.polyline(0.05)
    step = path.length / (len(line) - 1)
    msg = Path(header=Header(frame_id=MAP_FRAME, stamp=stamp))
    for k, point in enumerate(waypoints):
        nearest = int(np.argmin(np.hypot(*(line - point).T)))
        s = 0.0 if k == 0 else path.length if k == len(waypoints) - 1 else nearest * step
        heading = float(path.at([s])[0][0, 2])
        when = start + Duration(nanoseconds=round(s / path.speed * 1e9))
        msg.poses.append(PoseStamped(
            header=Header(frame_id=MAP_FRAME, stamp=when.to_msg()),
            pose=Pose(position=Point(x=float(point[0]), y=float(point[1])),
                      orientation=Quaternion(z=math.sin(heading / 2), w=math.cos(heading / 2)))))
    return msg


def path_from_message(msg):
    """
    Return (waypoints flattened, speed [m/s], start [s]) of a /formation/path, None if empty.

    The start is the header's stamp, the speed the smoothed path's length over the time to
    the last waypoint's stamp. A path in another frame, with fewer than two waypoints, a
    value not finite or within POSE_LIMIT, or its last stamp not after the header's is a
    ConfigError naming the topic.
    """
    if not msg.poses:
        return None
    flat = [v for p in msg.poses for v in (p.pose.position.x, p.pose.position.y)]
    first, last = Time.from_msg(msg.header.stamp), Time.from_msg(msg.poses[-1].header.stamp)
    why = (f'frame {msg.header.frame_id!r}, allowed {MAP_FRAME!r}'
           if msg.header.frame_id != MAP_FRAME else
           'one waypoint, allowed at least two' if len(msg.poses) < 2 else
           BAD_POSE if not all(math.isfinite(v) and abs(v) <= POSE_LIMIT for v in flat) else
           "its last waypoint's stamp not after the header's" if last <= first else '')
    if why:
        raise ConfigError(f'{PATH} is invalid: {why}')
    duration = (last - first).nanoseconds * 1e-9
    return flat, FormationPath.of(flat, 1.0).length / duration, first.nanoseconds * 1e-9


def diagnostic_array(stamp, statuses):
    """
    Return a DiagnosticArray of ``statuses``: (level, name, message, hardware_id, values).

    ``level`` health.OK / WARN / ERROR; ``values`` [(key, value)], each value as text.
    """
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    msg.status = [DiagnosticStatus(level=bytes([level]), name=name, message=message,
                                   hardware_id=hardware_id,
                                   values=[KeyValue(key=k, value=str(v)) for k, v in values])
                  for level, name, message, hardware_id, values in statuses]
    return msg


def recorded_topics(n, intruders=0):
    """[(topic, message type, QoS)] of what the supervisor records in the bag."""
    pose, telemetry = 'geometry_msgs/msg/Pose2D', 'std_msgs/msg/Float64MultiArray'
    robots = [(robot_topic(i, name), kind, qos) for i in range(n)
              for name, kind, qos in ((POSE, pose, POSE_QOS), (GOAL, pose, GOAL_QOS),
                                      (TELEMETRY_TOPIC, telemetry, POSE_QOS))]
    robots += [(intruder_topic(k), pose, POSE_QOS) for k in range(intruders)]
    return robots + [(MARKERS, 'visualization_msgs/msg/MarkerArray', VIEW_QOS),
                     (STATUS, 'std_msgs/msg/String', VIEW_QOS),
                     (MAP, 'nav_msgs/msg/OccupancyGrid', MAP_QOS),
                     (PATH, 'nav_msgs/msg/Path', PATH_QOS),
                     (DIAGNOSTICS, 'diagnostic_msgs/msg/DiagnosticArray', DIAGNOSTICS_QOS)]
