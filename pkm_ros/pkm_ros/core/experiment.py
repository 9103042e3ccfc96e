"""Experiment description (robot, scheme, gains, trajectory, rate) and its typed loader."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from pkm_ros.core.config import load_extending, load_yaml, merged, number, resolve, section
from pkm_ros.core.errors import ConfigError

TIMING_MODES = ("lockstep",)


@dataclass(frozen=True)
class ControllerSpec:
    """One controller of an experiment and the actuators it owns.

    Attributes:
        name: Its node name (``controller`` when an experiment has one).
        scheme: Control scheme (module in pkm_ros.core.controllers).
        gains: Gains mapping (from config/controllers or inline).
        actuators: The actuator names it commands; None: every actuator.
    """

    name: str
    scheme: str
    gains: dict[str, Any]
    actuators: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Experiment:
    """One run of one or several controllers (disjoint actuator sets) on one robot.

    Attributes:
        name: Experiment name (file stem).
        robot: Robot name or YAML path.
        scheme: Control scheme of the first controller (module in pkm_ros.core.controllers).
        gains: Gains mapping of the first controller (from config/controllers or inline).
        trajectory: Trajectory mapping (``type`` + its fields).
        rate_hz: Control rate [Hz].
        duration_s: Simulated time [s].
        command_delay_steps: Samples between a command's computation and its application.
        timing: ``lockstep`` (the plant owns time).
        metrics: Metric settings (bands, windows), used by pkm_ros.core.metrics.
        paper: The paper's figures to print beside ours.
        source: File it was read from.
        controllers: Every controller (the first is ``scheme``/``gains``); empty: one
            controller named ``controller`` owning every actuator.
    """

    name: str
    robot: str
    scheme: str
    gains: dict[str, Any]
    trajectory: dict[str, Any]
    rate_hz: float
    duration_s: float
    command_delay_steps: int = 0
    timing: str = "lockstep"
    metrics: dict[str, Any] = field(default_factory=dict)
    paper: dict[str, Any] = field(default_factory=dict)
    source: Path | None = None
    controllers: tuple[ControllerSpec, ...] = ()

    def controller_specs(self) -> tuple[ControllerSpec, ...]:
        """The experiment's controllers (one owning every actuator unless it lists them)."""
        return self.controllers or (ControllerSpec("controller", self.scheme, self.gains),)

    @property
    def period_ns(self) -> int:
        """Control period as an integer number of nanoseconds (stamps are exact multiples)."""
        return round(1e9 / self.rate_hz)

    @property
    def period_s(self) -> float:
        """Control period [s], exactly period_ns * 1e-9."""
        return self.period_ns * 1e-9

    @property
    def n_steps(self) -> int:
        """Number of control periods simulated."""
        return round(self.duration_s * 1e9 / self.period_ns)

    def with_overrides(self, rate_hz: float | None = None,
                       duration_s: float | None = None) -> Experiment:
        """Copy with a different rate or duration (CLI flags), validated."""
        changes: dict[str, float] = {}
        if rate_hz is not None:
            changes["rate_hz"] = _positive(rate_hz, "--rate")
        if duration_s is not None:
            changes["duration_s"] = _positive(duration_s, "--duration")
        return replace(self, **changes)


def embed_program(trajectory: dict[str, Any], where: str) -> dict[str, Any]:
    """A ``type: gcode`` trajectory with the text of its ``file`` as ``program``, so the
    experiment as run (and the bag that embeds it) holds the program itself. Other types, and
    a trajectory that already has its ``program``, are returned as they are."""
    file = trajectory.get("file")
    if trajectory.get("type") != "gcode" or "program" in trajectory or not isinstance(file, str):
        return trajectory  # (the trajectory refuses a gcode mapping without a usable file)
    from pkm_ros.core.trajectories.gcode import program_path
    from pkm_ros.core.trajectories.gcode_parser import read_program

    return {**trajectory, "program": read_program(str(program_path(file)), f"{where}.file")}


def gcode_trajectory(experiment: Experiment, file: str | Path) -> dict[str, Any]:
    """The experiment's ``type: gcode`` trajectory running G-code ``file`` (relative to the
    working directory) instead of its own program (``--gcode``)."""
    kind = experiment.trajectory.get("type")
    if kind != "gcode":
        raise ConfigError(f"--gcode: experiment {experiment.name} has trajectory type {kind!r}; "
                          "--gcode needs an experiment with trajectory type 'gcode'")
    from pkm_ros.core.trajectories.gcode_parser import read_program

    path = Path(file).resolve()
    return {**experiment.trajectory, "file": str(path), "program": read_program(str(path),
                                                                                "--gcode")}


def with_gcode_program(experiment: Experiment, file: str | Path, directory: Path) -> Experiment:
    """The experiment running G-code ``file`` (`gcode_trajectory`), written as
    ``directory/<name>.yaml`` (extending the experiment's own file) and loaded from there, so
    that nodes in other processes, which load the experiment from its file, run it too."""
    assert experiment.source is not None
    variant = {"extends": str(experiment.source.resolve()), "name": experiment.name,
               "trajectory": gcode_trajectory(experiment, file)}
    path = Path(directory) / f"{experiment.name}.yaml"
    if path.resolve() == experiment.source.resolve():
        raise ConfigError(f"--gcode: would overwrite the experiment file {path}")
    path.write_text(yaml.safe_dump(variant, sort_keys=False), encoding="utf-8")
    return replace(load_experiment(path), rate_hz=experiment.rate_hz,
                   duration_s=experiment.duration_s)


def _positive(value: float, name: str) -> float:
    if not value > 0.0:
        raise ConfigError(f"{name}: must be > 0, got {value}")
    return float(value)


def _inherit(parent: dict[str, Any], child: dict[str, Any]
             ) -> tuple[dict[str, Any], dict[str, Any]]:
    """What a variant does not take from the experiment it extends: its ``name`` (a variant
    is named by its own file), the other form of controller list, and the paper's figures,
    which belong to the experiment they were measured on: a variant (other gains,
    waypoints, encoders) is comparable only if it says so, with ``paper: inherit`` or
    ``paper: {inherit: true, ...}`` (its keys then override the parent's, e.g. the source)."""
    parent = dict(parent)
    parent.pop("name", None)
    parent_paper = parent.pop("paper", None) or {}
    paper = child.get("paper")
    if paper == "inherit":
        child = {**child, "paper": parent_paper}
    elif isinstance(paper, dict) and paper.get("inherit") is True:
        child = {**child, "paper": merged(parent_paper, {k: v for k, v in paper.items()
                                                          if k != "inherit"})}
    for one, other in (("controller", "controllers"), ("controllers", "controller")):
        if one in child:
            parent.pop(other, None)
    return parent, child


def load_experiment(name_or_path: str | Path) -> Experiment:
    """Read ``config/experiments/<name>.yaml`` (or a path) into an Experiment.

    A file with ``extends: OTHER`` starts from experiment OTHER and overrides what it sets
    (mappings key by key, e.g. only ``controller.gains``); it does not inherit OTHER's
    ``paper:`` figures unless it says ``paper: inherit`` (or ``paper: {inherit: true, ...}``).
    """
    path = resolve("experiments", name_or_path)
    data = load_extending(path, "experiments", _inherit)
    where = path.stem
    robot = data.get("robot")
    if not isinstance(robot, str) or not robot:
        raise ConfigError(f"{where}.robot: missing")
    specs = _controller_specs(data, where)
    timing = data.get("timing", "lockstep")
    if timing not in TIMING_MODES:
        raise ConfigError(f"{where}.timing: expected one of {TIMING_MODES}, got {timing!r}")
    delay = number(data, "command_delay_steps", where, default=0.0)
    if delay < 0 or delay != int(delay):
        raise ConfigError(f"{where}.command_delay_steps: expected an integer >= 0, got {delay}")
    return Experiment(
        name=str(data.get("name", where)),
        robot=robot,
        scheme=specs[0].scheme,
        gains=dict(specs[0].gains),
        trajectory=embed_program(section(data, "trajectory", where), f"{where}.trajectory"),
        rate_hz=number(data, "rate_hz", where, positive=True),
        duration_s=number(data, "duration_s", where, positive=True),
        command_delay_steps=int(delay),
        timing=timing,
        metrics=dict(data.get("metrics") or {}),
        paper=dict(data.get("paper") or {}),
        source=path,
        controllers=specs if data.get("controllers") is not None else (),
    )


def _controller_spec(data: Any, where: str, name: str, listed: bool) -> ControllerSpec:
    """One ``{scheme, gains[, name, actuators]}`` entry, its gains file resolved."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping with scheme and gains")
    scheme = data.get("scheme")
    if not isinstance(scheme, str) or not scheme:
        raise ConfigError(f"{where}.scheme: missing")
    gains = data.get("gains")
    if isinstance(gains, str):
        gains_path = resolve("controllers", gains)
        gains_file = load_yaml(gains_path)
        if gains_file.get("scheme") not in (None, scheme):
            raise ConfigError(
                f"{where}.gains: {gains_path.name} is for scheme "
                f"'{gains_file.get('scheme')}', not '{scheme}'")
        gains = section(gains_file, "gains", gains_path.stem)
    elif not isinstance(gains, dict):
        raise ConfigError(f"{where}.gains: expected a controller config name or a mapping")
    actuators = data.get("actuators")
    if listed:
        name = data.get("name", name)
        if not isinstance(name, str) or not name.isidentifier():
            raise ConfigError(f"{where}.name: expected a node name, got {name!r}")
        if not isinstance(actuators, list) or not actuators or \
                not all(isinstance(a, str) for a in actuators):
            raise ConfigError(f"{where}.actuators: expected a list of actuator names")
    elif actuators is not None:
        raise ConfigError(f"{where}.actuators: a single controller owns every actuator; "
                          "list several under controllers: to split them")
    return ControllerSpec(name, scheme, dict(gains),
                          tuple(actuators) if actuators is not None else None)


def _controller_specs(data: dict[str, Any], where: str) -> tuple[ControllerSpec, ...]:
    """``controller:`` (one, every actuator) or ``controllers:`` (a list of disjoint ones;
    which actuators exist is checked against the robot when the run is built)."""
    one, several = data.get("controller") is not None, data.get("controllers") is not None
    if not (one or several):
        raise ConfigError(f"{where}.controller: missing (or controllers: for several)")
    if one and several:
        raise ConfigError(f"{where}: give controller: or controllers:, not both")
    if one:
        return (_controller_spec(data["controller"], f"{where}.controller", "controller",
                                 False),)
    listed = data["controllers"]
    if not isinstance(listed, list) or not listed:
        raise ConfigError(f"{where}.controllers: expected a non-empty list")
    specs = tuple(_controller_spec(entry, f"{where}.controllers[{i}]", f"controller{i}", True)
                  for i, entry in enumerate(listed))
    names = [spec.name for spec in specs]
    for spec in specs:
        if names.count(spec.name) > 1:
            raise ConfigError(f"{where}.controllers: two controllers are named {spec.name}")
    owned = [a for spec in specs for a in spec.actuators or ()]
    for actuator in owned:
        if owned.count(actuator) > 1:
            raise ConfigError(f"{where}.controllers: actuator {actuator} is claimed twice")
    return specs
