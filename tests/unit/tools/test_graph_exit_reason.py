"""How the processes layout's supervisor names a node that failed."""

from __future__ import annotations

import subprocess
import sys

from pkm_ros.tools.graph import _exit_reason

CRASHING_NODE = """
import ctypes
from pkm_ros.nodes.common import spin_node

def crash():
    return ctypes.string_at(0)

spin_node(crash, [])
"""


def test_a_native_crash_in_a_node_is_named_with_its_signal_and_where_it_crashed() -> None:
    """A node process that segfaults inside ``spin_node`` leaves faulthandler's dump, and the
    supervisor's line names the signal, the fatal error and the innermost Python frame (with
    no dump it said only "no output", as finding 15 did)."""
    process = subprocess.run([sys.executable, "-c", CRASHING_NODE], capture_output=True,
                             timeout=60)
    assert process.returncode == -11, process.stderr.decode()
    reason = _exit_reason("controller", process.returncode, process.stdout + process.stderr)
    assert reason.startswith("controller: killed by SIGSEGV: Fatal Python error: "
                             "Segmentation fault"), reason
    assert "in crash" in reason, reason


def test_an_ordinary_failure_is_named_with_its_last_output_lines() -> None:
    """Without a dump the line ends with the node's last three output lines."""
    output = b"one\ntwo\n\nthree\nfour\n"
    assert _exit_reason("trajectory", 1, output) == "trajectory: exit code 1: two | three | four"
    assert _exit_reason("recorder", -9, b"") == "recorder: killed by SIGKILL: no output"


STOPPED_MID_CALLBACK = """
import rclpy
from rclpy.node import Node
from rclpy.task import Future
from std_msgs.msg import Empty
from pkm_ros.nodes.common import spin_node

class Stopped(Node):  # a node run as ours are: spun until its ``done``
    def __init__(self):
        super().__init__("stopped")
        self.done = Future()
        self.k = 0
        self.publisher = self.create_publisher(Empty, "x", 1)
        self.create_timer(0.05, self.on_timer)

    def on_timer(self):
        rclpy.shutdown()  # what rclpy's SIGTERM handler does, here inside a callback
        self.publisher.get_subscription_count()  # the context is gone: RCLError

raise SystemExit(spin_node(Stopped, []))
"""


def test_a_node_stopped_by_a_signal_mid_callback_exits_0_without_a_traceback() -> None:
    """The context shut down (SIGTERM: docker stop) while a callback still calls into it
    (RCLError: the context is invalid) is the stop asked for: exit 0, one line, no
    traceback (it was exit 1 and a traceback, which the supervisor reported as a crash)."""
    process = subprocess.run([sys.executable, "-c", STOPPED_MID_CALLBACK], capture_output=True,
                             timeout=60)
    err = process.stderr.decode()
    assert process.returncode == 0, err
    assert "stopped by a signal" in err and "Traceback" not in err, err
