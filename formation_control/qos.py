"""The QoS profiles: one for all pose traffic, one for latched goals."""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Poses, telemetry: a stream where only the newest sample matters (like sensor data):
# best effort, keep the last 5, volatile. Every pose publisher and subscriber uses it.
POSE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                      reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)

# Goals: latched, so an agent that starts (or restarts) late still gets its goal.
GOAL_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
