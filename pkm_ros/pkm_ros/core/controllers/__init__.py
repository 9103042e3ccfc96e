"""Control schemes: one module per scheme, each exposing ``CONTROLLER`` (a Controller class).

Adding a scheme is one module here plus one YAML in ``config/controllers``; nodes, CLI and
bench find it by name through `load_scheme`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

import numpy as np

from pkm_ros.core.controllers.base import Controller
from pkm_ros.core.controllers.slot import ControllerSlot
from pkm_ros.core.controllers.switching import Stage, SwitchingController
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.robots.base import Robot
from pkm_ros.core.robots.subset import RobotSubset

if TYPE_CHECKING:
    from pkm_ros.core.experiment import ControllerSpec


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


def check_gain_keys(scheme: str, gains: dict[str, Any], where: str) -> None:
    """Refuse a key of ``gains`` that scheme ``scheme`` does not read (its ``gain_keys``),
    without building the controller: what an experiment's loader checks its gains with.

    Raises:
        ConfigError: An unknown scheme, or an unknown key with the closest known one.
    """
    load_scheme(scheme).check_gain_keys(gains, where)


def build_controller(scheme: str, robot: Robot | RobotSubset, gains: dict[str, Any],
                     period_s: float) -> Controller:
    """Build a scheme's controller for ``robot`` (or the subset of it the controller owns)
    from a gains mapping (controller YAML)."""
    cls = load_scheme(scheme)
    return cls(robot, cls.config_from_mapping(gains, f"{scheme}.gains", robot), period_s)


def check_subset(spec: ControllerSpec) -> None:
    """Refuse a subset of the actuators for a scheme (the first or one switched to) whose law
    needs the whole robot."""
    if spec.actuators is None:
        return
    for scheme in (spec.scheme, *(switch.scheme for switch in spec.switches)):
        if not load_scheme(scheme).drives_subsets:
            raise ConfigError(f"controller {spec.name}: scheme {scheme} drives every "
                              "actuator of the robot, not a subset")


def with_switches(first: Controller, spec: ControllerSpec, robot: Robot | RobotSubset,
                  period_s: float) -> Controller | SwitchingController:
    """``first`` alone, or with the schemes ``spec`` switches to after it (its ``switches``)
    in a `SwitchingController`."""
    if not spec.switches:
        return first
    stages = [Stage(first)] + [
        Stage(build_controller(switch.scheme, robot, switch.gains, period_s), switch.at_s,
              switch.bumpless, switch.bumpless_tau_s) for switch in spec.switches]
    return SwitchingController(stages)


def build_slots(specs: tuple[ControllerSpec, ...], robot: Robot,
                period_s: float) -> list[ControllerSlot]:
    """Every controller of an experiment in its slot.

    Raises:
        ConfigError: An unknown actuator, an actuator no controller owns, or a scheme that
            cannot drive a subset.
    """
    slots, owned = [], []
    for spec in specs:
        names = spec.actuators or robot.actuator_names
        view: Robot | RobotSubset = robot if spec.actuators is None else \
            RobotSubset(robot, spec.actuators)
        check_subset(spec)
        controller = with_switches(build_controller(spec.scheme, view, spec.gains, period_s),
                                   spec, view, period_s)
        indices = np.array([robot.actuator_names.index(n) for n in names], dtype=int)
        slots.append(ControllerSlot(spec.name, controller, indices, tuple(names),
                                    robot.n_actuators))
        owned += names
    missing = [n for n in robot.actuator_names if n not in owned]
    if missing:
        raise ConfigError(f"no controller owns actuator {missing[0]} of {robot.name}")
    return slots
