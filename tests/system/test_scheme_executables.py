"""One executable per control scheme: ``<scheme>_controller`` for every scheme of the registry,
installed (pip and colcon) and starting a controller node of that scheme under that name."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from importlib.metadata import distribution
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context

from pkm_ros.core.config import config_dir
from pkm_ros.core.controllers import load_scheme
from pkm_ros.core.experiment import load_experiment
from pkm_ros.nodes import controller_node
from pkm_ros.nodes.scheme_executables import console_scripts, executable_name, scheme_modules
from pkm_ros.tools.regress import _known_schemes

REPO = Path(__file__).resolve().parents[2]
SCHEMES = scheme_modules()


def experiment_for(scheme: str) -> tuple[str, str]:
    """A shipped experiment with a controller of ``scheme``, and that controller's name."""
    for path in sorted((config_dir() / "experiments").glob("*.yaml")):
        for spec in load_experiment(path.stem).controller_specs():
            if spec.scheme == scheme:
                return path.stem, spec.name
    raise AssertionError(f"no shipped experiment uses scheme {scheme}")


def test_the_registry_lists_every_scheme_load_scheme_accepts() -> None:
    """The source scan setup.py uses finds exactly the schemes the loader accepts, the ones
    of the design card among them."""
    assert _known_schemes() == SCHEMES
    assert {"cascade_pid", "cascade_pid_lag", "pd", "npd", "apd", "affpd", "pid",
            "computed_torque"} <= set(SCHEMES)


def test_every_scheme_has_an_installed_console_script() -> None:
    """pkm_ros's metadata declares ``<scheme>_controller`` for each scheme (what setup.py
    derives), and pip installed it beside this interpreter."""
    declared = {ep.name: ep.value for ep in distribution("pkm_ros").entry_points
                if ep.group == "console_scripts"}
    expected = dict(line.split(" = ") for line in console_scripts())
    assert {name: declared.get(name) for name in expected} == expected
    for scheme in SCHEMES:
        script = Path(sys.executable).parent / executable_name(scheme)
        assert script.is_file() and os.access(script, os.X_OK), script


@pytest.mark.parametrize("scheme", SCHEMES)
def test_each_entry_point_starts_its_scheme_under_its_node_name(
        scheme: str, ros_domain: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """The console script's function builds a controller node named ``<scheme>_controller``
    running that scheme, whatever the experiment's own controller name."""
    entry = next(ep for ep in distribution("pkm_ros").entry_points
                 if ep.group == "console_scripts" and ep.name == executable_name(scheme))
    experiment, controller_name = experiment_for(scheme)
    seen: dict[str, object] = {}

    def build_only(factory, args):  # spin_node without the spin
        rclpy.init(args=args, domain_id=ros_domain)
        try:
            node = factory()
            seen.update(name=node.get_name(), scheme=node.get_parameter("scheme").value,
                        controller=type(node.controller))
            node.destroy_node()
        finally:
            rclpy.try_shutdown()
        return 0

    monkeypatch.setattr(controller_node, "spin_node", build_only)
    args = [executable_name(scheme), "--ros-args", "-p", f"experiment:={experiment}",
            "-p", f"controller_name:={controller_name}"]
    assert entry.load()(args) == 0
    assert seen == {"name": executable_name(scheme), "scheme": scheme,
                    "controller": load_scheme(scheme)}


def test_an_installed_executable_runs_in_the_ros_graph(ros_domain: int, tmp_path: Path) -> None:
    """``npd_controller`` started as a process appears in the graph under its name, reports
    scheme npd, and exits 0 on SIGINT."""
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter_client import AsyncParameterClient

    exe = Path(sys.executable).parent / "npd_controller"
    process = subprocess.Popen([str(exe), "--ros-args", "-p", "experiment:=veloce_p2p_npd"],
                               cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        probe = rclpy.create_node("probe", context=context)
        client = AsyncParameterClient(probe, "npd_controller")
        deadline = time.monotonic() + 60.0
        while not client.wait_for_services(timeout_sec=0.5):
            assert process.poll() is None, process.communicate()[0].decode()
            assert time.monotonic() < deadline, "npd_controller never offered its parameters"
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(probe)
        # A request sent before the server has matched our response reader is answered into
        # the void (a DDS service discovery race), so ask again until the deadline.
        future = client.get_parameters(["scheme"])
        executor.spin_until_future_complete(future, timeout_sec=2.0)
        while future.result() is None:
            assert process.poll() is None, process.communicate()[0].decode()
            assert time.monotonic() < deadline, "npd_controller never answered get_parameters"
            future = client.get_parameters(["scheme"])
            executor.spin_until_future_complete(future, timeout_sec=2.0)
        assert future.result().values[0].string_value == "npd"
        assert "npd_controller" in probe.get_node_names()
        executor.shutdown()
        probe.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
        output = process.communicate(timeout=20)[0].decode()
    assert process.returncode == 0, output


def test_colcon_installs_every_scheme_executable(tmp_path: Path) -> None:
    """``ros2 run pkm_ros <scheme>_controller`` resolves after a colcon build: each is in
    install/pkm_ros/lib/pkm_ros, and the config is in the installed package too."""
    colcon = Path(sys.executable).parent / "colcon"
    if not colcon.exists():
        colcon = Path(shutil.which("colcon") or "colcon")
    subprocess.run([str(colcon), "build", "--base-paths", str(REPO), "--build-base",
                    str(tmp_path / "build"), "--install-base", str(tmp_path / "install")],
                   cwd=tmp_path, check=True, capture_output=True, timeout=300)
    lib = tmp_path / "install" / "pkm_ros" / "lib" / "pkm_ros"
    for scheme in SCHEMES:
        assert os.access(lib / executable_name(scheme), os.X_OK), scheme
    site = next((tmp_path / "install" / "pkm_ros" / "lib").glob("python3*/site-packages"))
    assert (site / "pkm_ros" / "config" / "experiments" / "planar_p2p_pid.yaml").is_file()
