"""The colcon / ``ros2 run`` layout: executables in lib/pkm_ros, found via the ament index."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
EXECUTABLES = ("plant", "trajectory", "recorder", "controller", "computed_torque_controller",
               "pid_controller", "pkm")


@pytest.fixture(scope="module")
def install(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Build both packages with colcon into a temporary workspace; return install/."""
    colcon = Path(sys.executable).parent / "colcon"
    if not colcon.exists():
        colcon = Path(shutil.which("colcon") or "colcon")
    base = tmp_path_factory.mktemp("colcon")
    subprocess.run([str(colcon), "build", "--base-paths", str(REPO), "--build-base",
                    str(base / "build"), "--install-base", str(base / "install")],
                   cwd=base, check=True, capture_output=True, timeout=300)
    return base / "install"


def sourced_env(install: Path) -> dict[str, str]:
    """The environment ``. install/setup.sh`` gives, as ros2run would see it."""
    out = subprocess.run(["sh", "-c", f". {install}/setup.sh && env"], capture_output=True,
                         text=True, check=True)
    env = dict(line.split("=", 1) for line in out.stdout.splitlines() if "=" in line)
    env.pop("PKM_CONFIG_DIR", None)
    return env


def test_ament_index_resolves_every_executable(install: Path) -> None:
    """get_package_prefix('pkm_ros')/lib/pkm_ros/<exe> exists and is executable for each node."""
    env = sourced_env(install)
    code = ("from ament_index_python.packages import get_package_prefix;"
            "print(get_package_prefix('pkm_ros'))")
    prefix = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, check=True).stdout.strip()
    assert Path(prefix) == install / "pkm_ros"
    for exe in EXECUTABLES:
        path = Path(prefix) / "lib" / "pkm_ros" / exe
        assert path.is_file() and os.access(path, os.X_OK), exe


def test_installed_plant_runs_and_stops_cleanly_on_sigint(install: Path, tmp_path: Path,
                                                         ros_domain: int) -> None:
    """``ros2 run pkm_ros plant`` with an experiment name starts (share/ config), exits 0."""
    env = sourced_env(install)
    env.update(ROS_DOMAIN_ID=str(ros_domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    exe = install / "pkm_ros" / "lib" / "pkm_ros" / "plant"
    process = subprocess.Popen([str(exe), "--ros-args", "-p",
                                "experiment:=planar_p2p_computed_torque"],
                               env=env, cwd=tmp_path, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT)
    time.sleep(4.0)
    assert process.poll() is None, process.communicate()[0].decode()
    process.send_signal(signal.SIGINT)
    output = process.communicate(timeout=20)[0].decode()
    assert process.returncode == 0, output
    assert "Traceback" not in output


def test_installed_controller_reports_a_bad_parameter_in_one_line(
        install: Path, tmp_path: Path, ros_domain: int) -> None:
    """An unknown experiment given to an installed node is one line on stderr, exit code 2."""
    env = sourced_env(install)
    env.update(ROS_DOMAIN_ID=str(ros_domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    exe = install / "pkm_ros" / "lib" / "pkm_ros" / "computed_torque_controller"
    out = subprocess.run([str(exe), "--ros-args", "-p", "experiment:=nope"], env=env,
                         cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert "unknown experiment 'nope'" in out.stderr
    assert "Traceback" not in out.stderr
