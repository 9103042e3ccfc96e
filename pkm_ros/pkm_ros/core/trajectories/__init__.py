"""Reference trajectories: one module per type, each exposing ``from_config``."""

from __future__ import annotations

import importlib
from typing import Any

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.trajectories.base import ReferenceTrajectory


def build_trajectory(data: dict[str, Any], robot: Robot,
                     where: str = "trajectory") -> ReferenceTrajectory:
    """Build the trajectory named by ``data['type']`` for ``robot``."""
    kind = data.get("type")
    if not isinstance(kind, str) or not kind.isidentifier() or kind == "base":
        raise ConfigError(f"{where}.type: missing or invalid trajectory type {kind!r}")
    try:
        module = importlib.import_module(f"pkm_ros.core.trajectories.{kind}")
    except ModuleNotFoundError:
        raise ConfigError(f"{where}.type: unknown trajectory type '{kind}'") from None
    return module.from_config(data, robot, where)
