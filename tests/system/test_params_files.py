"""`pkm params EXPERIMENT --out DIR`: one ROS parameter file per node, and the graph started
node by node from those files alone (``--ros-args --params-file``) runs to the end."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml
from support import bag_info, one_line_error, pkm

from pkm_ros.nodes.recorder_node import COMMAND_PUBLISHERS

MODULES = {"plant": "plant_node", "trajectory": "trajectory_node",
           "controller": "controller_node", "recorder": "recorder_node"}


def test_nodes_started_from_the_written_files_complete_the_run(ros_domain: int,
                                                               tmp_path: Path) -> None:
    """Four files (`<node>: ros__parameters:`), each node started from its file only: every
    node exits 0 and the bag holds every step's state and command."""
    out = pkm("params", "planar_p2p_pid", "--out", "params", "--bag", "bag", "--duration",
              "0.02", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    files = {path.stem: path for path in (tmp_path / "params").glob("*.yaml")}
    assert sorted(files) == sorted(MODULES)
    for node, path in files.items():
        parameters = yaml.safe_load(path.read_text())[node]["ros__parameters"]
        assert parameters["experiment"] == "planar_p2p_pid"
    processes = {node: subprocess.Popen(
        [sys.executable, "-m", f"pkm_ros.nodes.{MODULES[node]}", "--ros-args", "-r",
         f"__node:={node}", "--params-file", str(path)], cwd=tmp_path,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT) for node, path in files.items()}
    try:
        outputs = {node: p.communicate(timeout=120)[0].decode() for node, p in processes.items()}
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.kill()
    assert {n: p.returncode for n, p in processes.items()} == dict.fromkeys(MODULES, 0), outputs
    info = bag_info(tmp_path / "bag")
    counts = {t["topic_metadata"]["name"]: t["message_count"]
              for t in info["topics_with_message_count"]}
    assert counts["/pkm/encoder_state"] == 41 and counts["/pkm/command/effort"] >= 40
    assert info["custom_data"][COMMAND_PUBLISHERS] == "controller"


def test_an_existing_out_directory_is_refused_before_anything_is_written(
        tmp_path: Path) -> None:
    """`--out` naming an existing directory: one line, exit 2, nothing written in it."""
    (tmp_path / "params").mkdir()
    out = pkm("params", "planar_p2p_pid", "--out", "params", cwd=tmp_path)
    assert "--out" in one_line_error(out.returncode, out.stderr)
    assert list((tmp_path / "params").iterdir()) == []
