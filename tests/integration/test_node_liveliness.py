"""Without a supervisor (nodes started one by one, as `ros2 run` or containers do), a node
whose process dies ends the others within 2 s through DDS liveliness."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import pytest
from support import wait_for_sim_time

from pkm_ros.core.experiment import load_experiment
from pkm_ros.nodes.common import EXIT_RUN_FAILED
from pkm_ros.nodes.recorder_node import EXIT_RECORDING_FAILED
from pkm_ros.tools.graph import node_command, node_parameters

NODES = ("recorder", "controller", "trajectory", "plant")


def _start(tmp_path: Path) -> dict[str, subprocess.Popen[bytes]]:
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=60.0)
    params = node_parameters(experiment, tmp_path / "bag")
    return {name: subprocess.Popen(node_command(name, params[name], name == "controller"),
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            for name in NODES}


def _wait_all(processes: dict[str, subprocess.Popen[bytes]], timeout_s: float) -> float:
    start = time.monotonic()
    for process in processes.values():
        process.wait(timeout=max(0.1, timeout_s - (time.monotonic() - start)))
    return time.monotonic() - start


@pytest.mark.parametrize("victim", ["plant", "controller"])
def test_a_dead_node_ends_every_other_node_within_two_seconds(ros_domain: int, tmp_path: Path,
                                                              victim: str) -> None:
    """SIGKILL of the plant (or of the controller) at the run's first step: every other node
    exits within 2 s with a failure status, the plant's message (or the survivors' stderr)
    naming the dead node (the earliest kill: a node that had not yet matched the plant's
    liveliness would wait for it forever, so the plant starts only once each has)."""
    processes = _start(tmp_path)
    try:
        wait_for_sim_time(0.0, timeout_s=30.0)
        assert all(p.poll() is None for p in processes.values()), "a node ended early"
        processes[victim].send_signal(signal.SIGKILL)
        survivors = {n: p for n, p in processes.items() if n != victim}
        elapsed = _wait_all(survivors, timeout_s=10.0)
        assert elapsed < 2.0 + 0.5, elapsed
        outputs = {n: p.stdout.read().decode() for n, p in survivors.items()}
        statuses = {n: p.returncode for n, p in survivors.items()}
        expected = {n: EXIT_RUN_FAILED for n in survivors}
        expected["recorder"] = EXIT_RECORDING_FAILED if victim == "plant" else EXIT_RUN_FAILED
        if victim == "controller":
            expected["plant"] = EXIT_RUN_FAILED
        assert statuses == expected, (statuses, outputs)
        assert all(f"{victim} is gone" in outputs[n] for n in survivors
                   if victim == "plant" or n == "plant"), outputs
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.kill()
            process.wait()
