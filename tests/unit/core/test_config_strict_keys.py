"""Unknown keys in every YAML we read are refused, naming the file, the key path and the closest
valid key (pkm_ros.core.config.check_keys and the readers that call it)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from pkm_ros.core.config import UnknownKeyError, check_keys, closest_key, config_dir
from pkm_ros.core.controllers import build_controller, load_scheme
from pkm_ros.core.controllers.switching import SwitchingController
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.robots import load_robot
from pkm_ros.core.simulate import build_run
from pkm_ros.core.trajectories import build_trajectory

BASE = "planar_p2p_computed_torque"
PID_GAINS = {"kp": 1.0e4, "ki": 0.0, "kd": 100.0}


def write_yaml(path: Path, data: dict[str, Any]) -> Path:
    """Write ``data`` as YAML to ``path`` and return it."""
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def refusal(path: Path, loader: Any = load_experiment) -> str:
    """The one-line message with which ``loader`` refuses ``path``."""
    with pytest.raises(ConfigError) as raised:
        loader(path)
    message = str(raised.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(("changes", "expected"), [
    ({"duraton_s": 0.2}, "unknown key 'duraton_s' (did you mean 'duration_s'?)"),
    ({"controler": {"scheme": "pid", "gains": PID_GAINS}},
     "unknown key 'controler' (did you mean 'controller'?)"),
    ({"controller": {"scheme": "pid", "gains": {**PID_GAINS, "kp_typo": 2.0}}},
     "unknown key 'controller.gains.kp_typo' (did you mean 'kp'?)"),
    ({"controller": {"scheme": "pid", "gain": PID_GAINS}},
     "unknown key 'controller.gain' (did you mean 'gains'?)"),
    ({"trajectory": {"type": "p2p_quintic", "segment_duraton_s": 0.07,
                     "waypoints": [[0.1095, 0.073246], [0.117, 0.074372]]}},
     "unknown key 'trajectory.segment_duraton_s' (did you mean 'segment_duration_s'?)"),
    ({"metrics": {"settling_band": 1e-5}},
     "unknown key 'metrics.settling_band' (did you mean 'settling_band_m'?)"),
])
def test_experiment_typos_name_file_key_path_and_closest_key(
        write_experiment, changes: dict[str, Any], expected: str) -> None:
    """A misspelt experiment, controller, gain, trajectory or metrics key is refused naming the
    file, the key path and the closest valid key, instead of running the defaults."""
    path = write_experiment(BASE, name="typo", **changes)
    assert refusal(path) == f"experiment typo.yaml: {expected}"


def test_typo_in_a_gains_file_names_that_file(tmp_path: Path, write_experiment) -> None:
    """A misspelt gain in a config/controllers-style file names that file and the gain."""
    gains = write_yaml(tmp_path / "my_gains.yaml", {
        "scheme": "computed_torque", "gains": {"natural_frequency_rad_s": 377.0,
                                               "damping_ratio": 1.0, "kii": 4.3e6}})
    path = write_experiment(BASE, controller={"scheme": "computed_torque",
                                              "gains": str(gains)})
    assert refusal(path) == ("controller my_gains.yaml: unknown key 'gains.kii' (did you mean "
                             "'ki'?)")


def test_typo_at_the_top_of_a_gains_file_is_refused(tmp_path: Path, write_experiment) -> None:
    """A misspelt top-level key of a gains file (``schem``) is refused naming the file."""
    gains = write_yaml(tmp_path / "g.yaml", {"schem": "pid", "gains": PID_GAINS})
    path = write_experiment(BASE, controller={"scheme": "pid", "gains": str(gains)})
    assert refusal(path) == "controller g.yaml: unknown key 'schem' (did you mean 'scheme'?)"


@pytest.mark.parametrize(("changes", "expected"), [
    ({"modle": "planar2dof"}, "unknown key 'modle' (did you mean 'model'?)"),
    ({"parameters": {"l2": {"value": 0.07, "unit": "m", "source": "s"}}},
     "unknown key 'parameters.l2' (did you mean 'l'?)"),
    ({"plant": {"sensors": {"encoder": {"resolutoin": 1e-7}}}},
     "unknown key 'plant.sensors.encoder.resolutoin' (did you mean 'resolution'?)"),
    ({"plant": {"integrator": {"max_substep": 1e-4}}},
     "unknown key 'plant.integrator.max_substep' (did you mean 'max_substep_s'?)"),
    ({"plant": {"friction": {"viscuos": {"value": 1.0, "unit": "N*s/m", "source": "s"}}}},
     "unknown key 'plant.friction.viscuos' (did you mean 'viscous'?)"),
    ({"plant": {"actuators": {"effort_limt": 1.0}}},
     "unknown key 'plant.actuators.effort_limt' (did you mean 'effort_limit'?)"),
])
def test_robot_typos_name_file_key_path_and_closest_key(tmp_path: Path,
                                                        changes: dict[str, Any],
                                                        expected: str) -> None:
    """A misspelt robot key (top level, parameter, plant part) is refused naming the robot file,
    the key path and the closest valid key, before the plant is built."""
    path = write_yaml(tmp_path / "my_robot.yaml", {"extends": "planar2dof", **changes})
    assert refusal(path, load_robot) == f"robot my_robot.yaml: {expected}"


def test_mappings_built_in_code_are_checked_too() -> None:
    """Trajectory, gains and plant mappings that come from no file (node parameters, a bag's
    experiment) are refused by the same check, naming their dotted path."""
    robot = load_robot("planar2dof")
    with pytest.raises(ConfigError, match=re.escape(
            "trajectory: unknown key 'waypoint' (did you mean 'waypoints'?)")):
        build_trajectory({"type": "p2p_quintic", "waypoint": []}, robot)
    with pytest.raises(ConfigError, match=re.escape(
            "pid.gains: unknown key 'kdd' (did you mean 'kd'?)")):
        build_controller("pid", robot, {**PID_GAINS, "kdd": 1.0}, 5e-4)
    robot.plant_section = {**robot.plant_section, "fricton": {}}
    with pytest.raises(ConfigError, match=re.escape(
            "planar2dof.plant: unknown key 'fricton' (did you mean 'friction'?)")):
        build_plant(robot)


def test_check_keys_reports_the_first_unknown_key_in_file_order() -> None:
    """The first unknown key as written is reported; a key close to none gets no suggestion."""
    with pytest.raises(UnknownKeyError) as raised:
        check_keys({"a": 1, "zzz": 2, "bbb": 3}, ("a", "b"), "here")
    assert str(raised.value) == "here: unknown key 'zzz'"
    assert closest_key("kp_typo", ("kp", "ki", "kd", "k_awp")) == "kp"
    assert closest_key("duraton_s", ("duration_s", "rate_hz")) == "duration_s"


def test_extends_paper_and_description_stay_valid(tmp_path: Path) -> None:
    """The keys shipped files rely on besides the readers' own (``extends``, ``paper``,
    ``description``, ``name``) are accepted."""
    path = write_yaml(tmp_path / "variant.yaml", {
        "extends": BASE, "name": "variant", "description": "a variant", "paper": "inherit",
        "controller": {"scheme": "pid", "gains": PID_GAINS}})
    assert load_experiment(path).paper["source"].startswith("seed 001")
    robot = write_yaml(tmp_path / "r.yaml", {"extends": "planar2dof", "description": "x"})
    assert load_robot(robot).n_actuators == 2


def test_every_shipped_file_loads_and_gain_parameters_round_trip() -> None:
    """Every shipped experiment, robot and gains file passes the strict check, and the gains a
    controller node declares as ROS parameters are keys its scheme accepts."""
    for path in sorted((config_dir() / "robots").glob("*.yaml")):
        load_robot(path)
    for path in sorted((config_dir() / "experiments").glob("*.yaml")):
        experiment = load_experiment(path).with_overrides(duration_s=0.002)
        run = build_run(experiment)
        for slot, spec in zip(run.slots, experiment.controller_specs(), strict=True):
            laws = [stage.controller for stage in slot.controller.stages] \
                if isinstance(slot.controller, SwitchingController) else [slot.controller]
            names = [spec.scheme, *(switch.scheme for switch in spec.switches)]
            for law, name in zip(laws, names, strict=True):
                scheme = load_scheme(name)
                parameters = scheme.config_to_mapping(law.config)
                assert set(parameters) <= set(scheme.gain_keys), (path.name, name)
                scheme.config_from_mapping(parameters, name, law.robot)
