"""Control schemes: one module per scheme, each exposing ``CONTROLLER`` (a Controller class).

Adding a scheme is one module here plus one YAML in ``config/controllers``; nodes, CLI and
bench find it by name through `load_scheme`.
"""

from __future__ import annotations

import importlib
from typing import Any

from pkm_ros.core.controllers.base import Controller
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot


def load_scheme(scheme: str) -> type[Controller]:
    """Return the Controller class of ``pkm_ros.core.controllers.<scheme>``."""
    if not scheme.isidentifier() or scheme in ("base", "estimation"):
        raise ConfigError(f"unknown control scheme '{scheme}'")
    try:
        module = importlib.import_module(f"pkm_ros.core.controllers.{scheme}")
    except ModuleNotFoundError as error:
        if error.name and error.name.endswith(scheme):
            raise ConfigError(f"unknown control scheme '{scheme}'") from None
        raise
    controller = getattr(module, "CONTROLLER", None)
    if controller is None:
        raise ConfigError(f"control scheme module '{scheme}' defines no CONTROLLER")
    return controller


def build_controller(scheme: str, robot: Robot, gains: dict[str, Any],
                     period_s: float) -> Controller:
    """Build a scheme's controller for ``robot`` from a gains mapping (controller YAML)."""
    cls = load_scheme(scheme)
    return cls(robot, cls.config_from_mapping(gains, f"{scheme}.gains", robot), period_s)
