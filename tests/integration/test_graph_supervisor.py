"""The processes layout's supervisor: a dead node ends the whole graph quickly, named."""

from __future__ import annotations

import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest
from support import wait_for_sim_time

from pkm_ros.core.experiment import load_experiment
from pkm_ros.tools.graph import run_processes


@pytest.mark.parametrize("victim", ["plant", "recorder"])
def test_a_node_killed_before_step_0_ends_the_graph_within_two_seconds(
        ros_domain: int, tmp_path: Path, victim: str) -> None:
    """SIGKILL of a node as soon as it is started, while the others are still being brought
    up (the plant last: before, its death was seen only at its own turn, seconds later),
    ends every other node within 2 s, and the message names the node and the signal."""
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=30.0)
    killed_at: list[float] = []
    processes: dict[str, subprocess.Popen[bytes]] = {}

    def kill_now(started: dict[str, subprocess.Popen[bytes]]) -> None:
        processes.update(started)
        killed_at.append(time.monotonic())
        started[victim].send_signal(signal.SIGKILL)

    result = run_processes(experiment, tmp_path / "bag", on_started=kill_now, timeout_s=60.0)
    ended_at = time.monotonic()
    assert not result.ok
    assert f"{victim}: killed by SIGKILL" in result.message, result.message
    assert all(p.poll() is not None for p in processes.values())
    assert ended_at - killed_at[0] < 2.0 + 0.5, ended_at - killed_at[0]


@pytest.mark.parametrize("victim", ["plant", "controller", "trajectory", "recorder"])
def test_a_killed_node_ends_the_graph_within_two_seconds(ros_domain: int, tmp_path: Path,
                                                         victim: str) -> None:
    """SIGKILL of any node mid-run stops every other node within 2 s, and the run's message
    names the node and the signal."""
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=30.0)
    killed_at: list[float] = []
    processes: dict[str, subprocess.Popen[bytes]] = {}

    def kill_later(started: dict[str, subprocess.Popen[bytes]]) -> None:
        processes.update(started)

        def kill() -> None:
            wait_for_sim_time(0.5, timeout_s=60.0)  # mid-run, however long the start took
            killed_at.append(time.monotonic())
            started[victim].send_signal(signal.SIGKILL)

        threading.Thread(target=kill, daemon=True).start()

    result = run_processes(experiment, tmp_path / "bag", on_started=kill_later, timeout_s=60.0)
    ended_at = time.monotonic()
    assert killed_at, "the run ended before the node was killed"
    assert not result.ok
    assert f"{victim}: killed by SIGKILL" in result.message, result.message
    assert all(p.poll() is not None for p in processes.values())
    assert ended_at - killed_at[0] < 2.0 + 0.5, ended_at - killed_at[0]
