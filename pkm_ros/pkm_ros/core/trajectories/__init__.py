"""Reference trajectories: one module per type, each exposing ``from_config``."""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

from pkm_ros.core.config import check_keys
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories.base import ReferenceTrajectory


def _module(data: dict[str, Any], where: str) -> ModuleType:
    """The module of trajectory type ``data['type']``."""
    kind = data.get("type")
    if not isinstance(kind, str) or not kind.isidentifier() or kind == "base":
        raise ConfigError(f"{where}.type: missing or invalid trajectory type {kind!r}")
    try:
        module = importlib.import_module(f"pkm_ros.core.trajectories.{kind}")
    except ModuleNotFoundError:
        raise ConfigError(f"{where}.type: unknown trajectory type '{kind}'") from None
    if not hasattr(module, "from_config"):
        raise ConfigError(f"{where}.type: unknown trajectory type '{kind}'")
    return module


def check_trajectory_keys(data: dict[str, Any], where: str = "trajectory") -> None:
    """Refuse a key that trajectory type ``data['type']`` does not read (its module's
    ``KEYS``), without building it: what an experiment's loader and `build_trajectory` call.

    Raises:
        ConfigError: A missing or unknown type, or an unknown key with the closest known one.
    """
    check_keys(data, ("type", *_module(data, where).KEYS), where)


def build_trajectory(data: dict[str, Any], robot: Robot,
                     where: str = "trajectory") -> ReferenceTrajectory:
    """Build the trajectory named by ``data['type']`` for ``robot`` (its keys checked)."""
    check_trajectory_keys(data, where)
    return _module(data, where).from_config(data, robot, where)
