"""Helpers the tests share (a plain module: ``pythonpath = ["tests"]`` in pyproject)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import yaml

PKM = [sys.executable, "-m", "pkm_ros.tools.cli"]


def pkm(*args: str, cwd: Path, timeout_s: float = 300.0) -> subprocess.CompletedProcess[str]:
    """Run the ``pkm`` CLI in ``cwd`` with this process's environment (its ROS domain)."""
    return subprocess.run([*PKM, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout_s)


def one_line_error(status: int, stderr: str) -> str:
    """The single ``pkm: error: ...`` line of a refused command (exit code 2, no traceback)."""
    assert status == 2, stderr
    assert "Traceback" not in stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("pkm: error: ")
    return lines[0]


def bag_info(bag: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` of a bag's metadata.yaml."""
    return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def robot_yaml(name: str) -> dict[str, Any]:
    """A robot's config/robots YAML as a fresh mapping to edit (each call reads the file)."""
    from pkm_ros.core.config import resolve
    from pkm_ros.core.robots import robot_data

    return robot_data(resolve("robots", name))
