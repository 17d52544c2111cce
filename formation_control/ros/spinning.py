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
How the project's processes run their nodes: one executor per process, and a clean stop.

A stop (SIGINT, as a terminal's Ctrl-C sends to the whole process group, or SIGTERM) only
sets a flag: the spin loop ends between two callbacks, never inside one, and the process
then finishes its work (``at_exit``: records, a last log line) while its ROS context is
still valid, before it destroys its nodes and shuts rclpy down. rclpy's own handlers
would shut the context down at once, under a running timer or publisher: tracebacks,
"[FATAL] Exception in 'timers' callback", "publisher's context is invalid" and, with the
EventsExecutor, an abort of the whole process.
"""
import faulthandler

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from .ros_params import exit_on_config_error
from .stop_request import STOP
from ..core.params import ConfigError

CLEANUP_TIMEOUT = 10.0     # s from the end of the process's work to its exit, at most


def make_executor():
    """
    Return rclpy's EventsExecutor where this rclpy has it, else the single-threaded one.

    The EventsExecutor handles several times the callback rate (math S7).
    """
    try:
        from rclpy.experimental import EventsExecutor
    except ImportError:
        return SingleThreadedExecutor()
    return EventsExecutor()


def spin(executor, stop, done):
    """
    Run ``executor`` until a stop signal, ``done()``, or an external rclpy shutdown.

    spin_once in a loop: EventsExecutor.spin() of rclpy 7.1 runs no callback.
    """
    try:
        while stop.signal is None and not done() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except ExternalShutdownException:
        pass


def run(program, make_nodes, args=None, done=lambda: False, at_exit=lambda reason: None):
    """
    Run a process's nodes: its main.

    Init, build the nodes (a ConfigError ends it with one line and exit status 2), spin until
    a stop signal or ``done()``, then ``at_exit(reason)`` (reason: None when ``done()`` ended
    the run, else the signal's name), and clean up.
    """
    stop = STOP
    stop.install()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        nodes = make_nodes()
    except ConfigError as exc:
        rclpy.try_shutdown()
        exit_on_config_error(program, exc)
    executor = make_executor()
    try:
        for node in nodes:
            executor.add_node(node)
        spin(executor, stop, done)
        at_exit(stop.signal)
    finally:
        # the records are complete: a cleanup that hangs (rarely, rclpy's destroy_node can
        # busy-wait holding the GIL) ends the process with its stacks printed, exit status 1
        faulthandler.dump_traceback_later(CLEANUP_TIMEOUT, exit=True)
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
        faulthandler.cancel_dump_traceback_later()
