"""How the project's processes run their nodes: one executor per process."""
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from .params import ConfigError
from .ros_params import exit_on_config_error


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


def run(program, make_nodes, args=None, done=lambda: False, at_exit=lambda: None):
    """A process's main: init, build the nodes (a ConfigError ends it with one line and exit
    status 2), spin until shutdown or ``done()``, then ``at_exit()`` and clean up."""
    rclpy.init(args=args)
    try:
        nodes = make_nodes()
    except ConfigError as exc:
        rclpy.try_shutdown()
        exit_on_config_error(program, exc)
    try:
        spin(nodes, done)
    finally:
        at_exit()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
