"""Robot models: kinematics, the papers' simplified dynamics, and plant builders.

A robot is one module here plus one YAML in ``config/robots``; `load_robot` finds the module
named by the YAML's ``model`` field and calls its ``from_config``.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

from pkm_ros.core.config import load_extending, resolve
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot


def load_robot(name_or_path: str | Path) -> Robot:
    """Build the robot described by ``config/robots/<name>.yaml`` (or a YAML path).

    A file with ``extends: OTHER`` starts from robot OTHER's YAML and overrides what it sets
    (mappings key by key: e.g. one parameter, or a part of ``plant``).
    """
    path = resolve("robots", name_or_path)
    return robot_from_dict(robot_data(path), where=path.stem)


def robot_data(path: Path) -> dict[str, Any]:
    """A robot YAML's mapping, on top of the robot it ``extends`` (if any)."""
    return load_extending(path, "robots")


def robot_from_dict(data: dict[str, Any], where: str = "robot") -> Robot:
    """Build a robot from an already-parsed robot YAML mapping."""
    model = data.get("model")
    if not isinstance(model, str) or not model.isidentifier():
        raise ConfigError(f"{where}.model: missing or not a module name")
    try:
        module = importlib.import_module(f"pkm_ros.core.robots.{model}")
    except ModuleNotFoundError:
        raise ConfigError(f"{where}.model: unknown robot model '{model}'") from None
    return module.from_config(data, where)
