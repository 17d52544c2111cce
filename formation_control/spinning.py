"""How the project's processes run their nodes: one executor per process."""
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor


def make_executor():
    """rclpy's EventsExecutor where this rclpy has it (several times the callback rate of
    the SingleThreadedExecutor, SPEC S7), else the latter."""
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor()
    return EventsExecutor()


def spin(nodes, done=lambda: False):
    """Run ``nodes`` until shutdown (SIGINT / SIGTERM) or ``done()``. spin_once in a loop:
    EventsExecutor.spin() of rclpy 7.1 runs no callback."""
    executor = make_executor()
    for node in nodes:
        executor.add_node(node)
    try:
        while rclpy.ok() and not done():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
