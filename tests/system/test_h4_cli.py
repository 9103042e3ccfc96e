"""H-4 from the command line (seed 003): bad contact, sensor and trajectory input refused
before the run, and the contact-force safety stop."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from support import one_line_error, pkm

CONFIG = Path(__file__).resolve().parents[2] / "config"
ROBOTS = CONFIG / "robots"
CONTROLLERS = CONFIG / "controllers"


def _workpiece_variant(tmp_path: Path, name: str, edit) -> Path:
    """An experiment of h4_ellipse_impedance on a copy of h4_workpiece changed by ``edit``."""
    robot = yaml.safe_load((ROBOTS / "h4_workpiece.yaml").read_text())
    robot["name"] = f"h4_{name}"
    edit(robot["plant"])
    robot_path = tmp_path / f"h4_{name}.yaml"
    robot_path.write_text(yaml.safe_dump(robot))
    experiment = tmp_path / f"{name}.yaml"
    experiment.write_text(yaml.safe_dump({"name": name, "extends": "h4_ellipse_impedance",
                                          "robot": str(robot_path)}))
    return experiment


def _contact(plant: dict, field: str, value: object) -> None:
    plant["environment"]["contacts"][0][field]["value"] = value


@pytest.mark.parametrize(("name", "edit", "message"), [
    ("inside", lambda p: _contact(p, "centre", [0.0, 0.0, 0.1]),
     "plant.environment.contacts[0].centre: the start pose's tool tip already penetrates"),
    ("soft", lambda p: _contact(p, "stiffness", -1.0),
     "plant.environment.contacts[0].stiffness: must be > 0, got -1"),
    ("lost", lambda p: p["sensors"]["force_torque"][0].update(frame="nowhere"),
     "plant.sensors.force_torque.wrist.frame: the model has no frame 'nowhere'"),
])
def test_bad_contact_and_sensor_input_is_a_one_line_error(tmp_path: Path, name: str, edit,
                                                          message: str) -> None:
    """An obstacle the start pose penetrates, a non-positive stiffness and a sensor frame the
    model lacks are refused naming the field, exit 2, with nothing written."""
    experiment = _workpiece_variant(tmp_path, name, edit)
    out = pkm("run", str(experiment), "--bag", "b", cwd=tmp_path)
    assert message in one_line_error(out.returncode, out.stderr)
    assert not (tmp_path / "b").exists()


def test_a_circle_outside_the_workspace_is_a_one_line_error(tmp_path: Path) -> None:
    """A circle beyond the central bar's stroke is refused before any node, naming the field."""
    experiment = tmp_path / "wide.yaml"
    experiment.write_text(yaml.safe_dump({"name": "wide", "extends": "h4_sphere_circle_id",
                                          "trajectory": {"circle_radius_m": 0.145}}))
    out = pkm("run", str(experiment), "--bag", "b", cwd=tmp_path)
    assert "trajectory.circle_radius_m: the circle leaves the workspace at phi = 0 deg" in \
        one_line_error(out.returncode, out.stderr)
    assert not (tmp_path / "b").exists()


def test_a_zero_impedance_stiffness_is_a_one_line_error(tmp_path: Path) -> None:
    """A P_K entry of zero is refused before any node, naming the gain."""
    gains = yaml.safe_load((CONTROLLERS / "h4_impedance.yaml").read_text())
    gains["gains"]["stiffness"][1] = 0.0
    (tmp_path / "soft_gains.yaml").write_text(yaml.safe_dump(gains))
    experiment = tmp_path / "soft.yaml"
    experiment.write_text(yaml.safe_dump({
        "name": "soft", "extends": "h4_ellipse_impedance",
        "controller": {"scheme": "impedance", "gains": str(tmp_path / "soft_gains.yaml")}}))
    out = pkm("run", str(experiment), "--bag", "b", cwd=tmp_path)
    assert "impedance.gains.stiffness: P_K entries must be > 0" in \
        one_line_error(out.returncode, out.stderr)
    assert not (tmp_path / "b").exists()


def test_contact_force_beyond_the_safety_limit_stops_the_run(tmp_path: Path) -> None:
    """With a 20 N safety limit the impedance run stops at the first contact above it with the
    force named, exit 1."""
    experiment = _workpiece_variant(tmp_path, "guarded",
                                    lambda p: _contact(p, "safety_limit", 20.0))
    out = pkm("run", str(experiment), "--layout", "core", cwd=tmp_path, timeout_s=600.0)
    assert out.returncode == 1, out.stderr
    assert "exceeds the safety limit 20 N" in out.stderr
    assert "bag written so far" not in out.stderr
