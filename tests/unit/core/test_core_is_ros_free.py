"""The core never imports rclpy (layer rule 1 of DESIGN.md)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

CORE = Path(__file__).resolve().parents[3] / "pkm_ros" / "pkm_ros" / "core"


def test_no_core_module_imports_rclpy() -> None:
    """No import statement under pkm_ros/core names rclpy or a ROS message package."""
    forbidden = ("rclpy", "std_msgs", "sensor_msgs", "geometry_msgs", "trajectory_msgs")
    offenders = []
    for path in CORE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            offenders += [f"{path.name}: {n}" for n in names if n.split(".")[0] in forbidden]
    assert offenders == []


def test_running_the_core_loop_loads_no_rclpy() -> None:
    """A full pure-core simulation leaves rclpy out of sys.modules."""
    code = ("import sys; from pkm_ros.core.simulate import simulate;"
            "from pkm_ros.core.experiment import load_experiment;"
            "simulate(load_experiment('planar_p2p_computed_torque').with_overrides(duration_s=0.01));"
            "print('rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
