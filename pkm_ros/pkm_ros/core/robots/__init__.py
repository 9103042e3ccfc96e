"""Robot models: kinematics, the papers' simplified dynamics, and plant builders.

A robot is one module here plus one YAML in ``config/robots``; `load_robot` finds the module
named by the YAML's ``model`` field and calls its ``from_config``.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from pkm_ros.core.config import check_keys, load_extending, naming_file, resolve
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot

# top-level keys of every robot YAML (a model module adds its own as EXTRA_KEYS)
ROBOT_KEYS = ("name", "model", "description", "extends", "parameters", "plant", "safe_action")


def load_robot(name_or_path: str | Path) -> Robot:
    """Build the robot described by ``config/robots/<name>.yaml`` (or a YAML path).

    A file with ``extends: OTHER`` starts from robot OTHER's YAML and overrides what it sets
    (mappings key by key: e.g. one parameter, or a part of ``plant``).

    Raises:
        ConfigError: A missing or malformed value, or an unknown key anywhere in the file
            (its parameters, its plant parts), naming the file and the key path.
    """
    from pkm_ros.core.plant.assembly import check_plant_keys

    path = resolve("robots", name_or_path)
    data = robot_data(path)
    with naming_file("robots", path, path.stem):
        robot = robot_from_dict(data, where=path.stem)
        check_plant_keys(robot.plant_section, f"{path.stem}.plant")
    return robot


def robot_data(path: Path) -> dict[str, Any]:
    """A robot YAML's mapping, on top of the robot it ``extends`` (if any)."""
    return load_extending(path, "robots")


def robot_from_dict(data: dict[str, Any], where: str = "robot") -> Robot:
    """Build a robot from an already-parsed robot YAML mapping (its keys checked: ROBOT_KEYS
    and the model's EXTRA_KEYS at the top, the model's PARAMETER_KEYS in ``parameters``),
    with its ``safe_action`` section, if any, read into ``robot.safe_action``."""
    model = data.get("model")
    if not isinstance(model, str) or not model.isidentifier():
        raise ConfigError(f"{where}.model: missing or not a module name")
    try:
        module = importlib.import_module(f"pkm_ros.core.robots.{model}")
    except ModuleNotFoundError:
        raise ConfigError(f"{where}.model: unknown robot model '{model}'") from None
    check_keys(data, (*ROBOT_KEYS, *getattr(module, "EXTRA_KEYS", ())), where)
    robot: Robot = module.from_config(data, where)
    if "safe_action" in data:
        # imported here: the plant package imports this one
        from pkm_ros.core.plant.safe_action import safe_action_from_mapping

        robot.safe_action = safe_action_from_mapping(data["safe_action"],
                                                     f"{where}.safe_action", robot)
    return robot
