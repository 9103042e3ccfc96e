"""The README's example foreign controller (examples/pd_controller.py, default QoS) drives our
plant and trajectory in both layouts, and the bag records everything it sent."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from support import wait_for_sim_time

from pkm_ros.bags.reader import custom_data, read_record
from pkm_ros.core.experiment import load_experiment
from pkm_ros.tools.graph import run_composed, run_processes

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "examples" / "pd_controller.py"


@pytest.mark.parametrize("runner", [run_composed, run_processes], ids=["composed", "processes"])
def test_example_controller_drives_the_planar_stage(ros_domain: int, tmp_path: Path,
                                                    runner) -> None:
    """Declared as an external controller, the default-QoS example answers every state: the
    run ends OK, the bag holds one command per state (none lost to a QoS mismatch) and names
    the example as the node that drove it, and the stage ends near the target."""
    experiment = load_experiment("planar_p2p_pid")
    controller = subprocess.Popen([sys.executable, str(EXAMPLE), "--ros-args", "-r",
                                   "__node:=my_pd"], stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT)
    try:
        result = runner(experiment, tmp_path / "bag", external_controllers=("my_pd",),
                        timeout_s=120.0)
        assert result.ok and result.steps == experiment.n_steps, result.message
        assert controller.wait(timeout=10.0) == 0
    finally:
        if controller.poll() is None:
            controller.kill()
        controller.wait()
    record = read_record(tmp_path / "bag", ("x", "y"), "effort")
    assert len(record.command) == experiment.n_steps + 1
    assert np.all(np.isfinite(record.command[:-1]))
    assert custom_data(tmp_path / "bag")["pkm/command_publishers"] == "my_pd"
    final_error = np.abs(record.reference_q[-1] - record.encoder[-1])
    assert final_error.max() < 5e-5, final_error


@pytest.mark.parametrize("runner", [run_composed, run_processes], ids=["composed", "processes"])
def test_stampless_forward_commands_drive_the_stage_as_stamped_ones_do(
        ros_domain: int, tmp_path: Path, runner) -> None:
    """The example with ``--forward`` (Float64MultiArray on /pkm/effort_controller/commands,
    no stamp, as a ros2_control forward_command_controller takes them) drives 0.05 s of the
    planar stage: bitwise the encoder trace and commands of the same law sending stamped
    JointStates, and the bag holds each command at the step it answered."""
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=0.05)
    records = {}
    for mode in ("stamped", "forward"):
        controller = subprocess.Popen(
            [sys.executable, str(EXAMPLE), *(("--forward",) if mode == "forward" else ()),
             "--ros-args", "-r", "__node:=my_pd"], stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT)
        try:
            result = runner(experiment, tmp_path / mode, external_controllers=("my_pd",),
                            timeout_s=120.0)
            assert result.ok and result.steps == experiment.n_steps, (mode, result.message)
            assert controller.wait(timeout=10.0) == 0
        finally:
            if controller.poll() is None:
                controller.kill()
            controller.wait()
        records[mode] = read_record(tmp_path / mode, ("x", "y"), "effort")
        assert custom_data(tmp_path / mode)["pkm/command_publishers"] == "my_pd"
    stamped, forward = records["stamped"], records["forward"]
    assert np.all(np.isfinite(forward.command[:-1]))
    np.testing.assert_array_equal(forward.encoder, stamped.encoder)
    np.testing.assert_array_equal(forward.command[:-1], stamped.command[:-1])


def test_regress_replays_a_run_to_the_example_controller(ros_domain: int,
                                                          tmp_path: Path) -> None:
    """`regress --controller external` drives the example (which answers every state, the
    final one included, and learns the run from the `started` status) and finds its
    commands bitwise identical to the ones it recorded, with none left unanswered."""
    from pkm_ros.tools.regress import regress

    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=0.02)
    for step in ("record", "regress"):
        controller = subprocess.Popen([sys.executable, str(EXAMPLE), "--ros-args", "-r",
                                       "__node:=my_pd"], stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT)
        try:
            if step == "record":
                result = run_composed(experiment, tmp_path / "bag",
                                      external_controllers=("my_pd",), timeout_s=60.0)
                assert result.ok, result.message
            else:
                regressed = regress(tmp_path / "bag", "external", timeout_s=30.0)
            assert controller.wait(timeout=10.0) == 0
        finally:
            if controller.poll() is None:
                controller.kill()
            controller.wait()
    assert regressed.comparison.ok, regressed.comparison.summary("N")
    assert regressed.comparison.compared == experiment.n_steps
    assert regressed.unanswered == 0


def test_a_late_default_qos_controller_misses_nothing(ros_domain: int, tmp_path: Path) -> None:
    """The example (VOLATILE subscriptions) started 4 s after the graph: the declared graph
    waits for it, the references reach it, and the bag holds each state once (no re-sent
    copies of t = 0)."""
    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=0.05)
    result: list = []

    def run() -> None:
        result.append(run_processes(experiment, tmp_path / "bag",
                                    external_controllers=("my_pd",), timeout_s=60.0))

    import threading
    import time

    graph = threading.Thread(target=run)
    graph.start()
    time.sleep(4.0)
    controller = subprocess.Popen([sys.executable, str(EXAMPLE), "--ros-args", "-r",
                                   "__node:=my_pd"], stdout=subprocess.PIPE,
                                  stderr=subprocess.STDOUT)
    try:
        graph.join(timeout=60.0)
        assert result and result[0].ok, result and result[0].message
        assert controller.wait(timeout=10.0) == 0
    finally:
        if controller.poll() is None:
            controller.kill()
        controller.wait()
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / "bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/pkm/encoder_state"] == experiment.n_steps + 1
    assert counts["/pkm/command/effort"] == experiment.n_steps + 1  # it answers the last too


def test_a_killed_example_ends_the_composed_run_within_two_seconds(ros_domain: int,
                                                                    tmp_path: Path) -> None:
    """The example announces its liveliness: SIGKILL of it mid-run (at t = 0.05 s) ends the
    composed graph (one process: no supervisor) within 2 s, the plant naming it."""
    import signal
    import threading
    import time

    experiment = load_experiment("planar_p2p_pid").with_overrides(duration_s=60.0)
    controller = subprocess.Popen([sys.executable, str(EXAMPLE), "--ros-args", "-r",
                                   "__node:=my_pd"], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
    killed_at: list[float] = []

    def kill_later() -> None:
        # mid-run, once it has answered 100 states (a fixed delay was before step 0 on a
        # loaded machine: a node killed before the plant saw it alive is caught only by the
        # command timeout, as an external controller is watched, not awaited)
        wait_for_sim_time(0.05, timeout_s=60.0)
        killed_at.append(time.monotonic())
        controller.send_signal(signal.SIGKILL)

    threading.Thread(target=kill_later, daemon=True).start()
    try:
        result = run_composed(experiment, tmp_path / "bag", external_controllers=("my_pd",),
                              timeout_s=60.0)
        ended_at = time.monotonic()
    finally:
        if controller.poll() is None:
            controller.kill()
        controller.wait()
    assert killed_at and not result.ok
    assert "my_pd is gone" in result.message, result.message
    assert ended_at - killed_at[0] < 2.0 + 0.5, ended_at - killed_at[0]
