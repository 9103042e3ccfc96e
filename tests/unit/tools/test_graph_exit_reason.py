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
