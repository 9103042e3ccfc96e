"""Experiment description (robot, scheme, gains, trajectory, rate) and its typed loader, and
the rules its timing obeys wherever it comes from (YAML, ``pkm run`` flags, node parameters).
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from pkm_ros.core.config import (
    InvalidValueError,
    check_keys,
    checked_number,
    load_extending,
    load_yaml,
    merged,
    named,
    naming_file,
    resolve,
    section,
)
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.faults import (
    FaultSpec,
    check_nodes,
    check_seed,
    check_windows,
    parse_faults,
)
from pkm_ros.core.faults import check_timing as check_fault_timing

if TYPE_CHECKING:
    from pkm_ros.core.plant.base import Plant
    from pkm_ros.core.robots.base import Robot
    from pkm_ros.core.trajectories.base import ReferenceTrajectory

# lockstep: the plant waits for each step's command (sim time, bit-reproducible); realtime: the
# plant is paced by the wall clock and applies the latest command it has (zero-order hold)
TIMING_MODES = ("lockstep", "realtime")
EXPERIMENT_KEYS = ("name", "description", "extends", "robot", "controller", "controllers",
                   "trajectory", "rate_hz", "duration_s", "command_delay_steps", "timing",
                   "faults", "fault_seed", "metrics", "paper")
CONTROLLER_KEYS = ("scheme", "gains", "name", "actuators", "switches")
SWITCH_KEYS = ("at_s", "scheme", "gains", "bumpless", "bumpless_tau_s")
DEFAULT_BUMPLESS_TAU_S = 0.01  # [s] assumed: 100 steps at 10 kHz, 20 at 2 kHz
GAINS_FILE_KEYS = ("scheme", "robot", "description", "gains")
# every setting a metric set of pkm_ros.core.metric_sets reads from ``metrics:``
METRICS_KEYS = ("kind", "settling_band_m", "endpoint_window_s", "start_s", "end_s", "skip_s",
                "contact_wrench", "contact_threshold_n", "steady_settle_s")
# The fastest control rate a run may have. The papers' fastest loop is seed 004's 10 kHz (xPC
# Target; the shipped experiments run at 1-10 kHz). The plant integrates each period in
# substeps of at most max_substep_s (100 us in every shipped robot, closed_chain.py), so above
# 10 kHz a period is a single substep and a faster rate adds steps (and bag bytes) without
# making the plant any more accurate. 100 kHz (a 10 us period, exact in integer nanoseconds)
# leaves 10x headroom for rate studies and refuses the typo asking for 1e9 steps a second.
MAX_RATE_HZ = 100_000.0
_RATE_WHY = "10x the papers' fastest 10 kHz loop; the plant's 100 us substeps gain nothing above"
# Share of the available memory a run may be predicted to fill (`check_run_fits`).
MEMORY_SHARE = 0.5
FLOAT_BYTES = 8  # every recorded column is float64 (core/simulate.py, bags/reader.py)


def check_rate_hz(value: Any) -> float:
    """A control rate [Hz]: a number in (0, MAX_RATE_HZ] (``rate_hz``, ``--rate``, ``--rates``).

    Raises:
        InvalidValueError: Not a number, <= 0 or above MAX_RATE_HZ (the caller names it).
    """
    return float(checked_number(value, above=0.0, maximum=MAX_RATE_HZ, unit="Hz",
                                why=_RATE_WHY))


def check_duration_s(value: Any) -> float:
    """A simulated time [s]: a finite number > 0 (``duration_s``, ``--duration``).

    Raises:
        InvalidValueError: Not a number, not finite or <= 0 (the caller names it).
    """
    return float(checked_number(value, above=0.0))


def check_timing(value: Any) -> str:
    """A timing mode, one of TIMING_MODES (``timing`` in YAML, ``--timing``, the nodes'
    ``timing`` parameter).

    Raises:
        InvalidValueError: Not one of them (the caller names it).
    """
    if value not in TIMING_MODES:
        raise InvalidValueError(f"expected one of {', '.join(TIMING_MODES)}, got {value!r}")
    return str(value)


def check_delay_steps(value: Any) -> int:
    """Samples between a command's computation and its application: an integer >= 0
    (``command_delay_steps`` in YAML and as the plant's parameter).

    Raises:
        InvalidValueError: Not an integer or negative (the caller names it).
    """
    return int(checked_number(value, integer=True, minimum=0))


@dataclass(frozen=True)
class SwitchSpec:
    """A controller's hand-over to another scheme at a sim time
    (`pkm_ros.core.controllers.switching`).

    Attributes:
        at_s: Switch time [s]: the switch falls on the step nearest it; None: only on
            request (the controller node's switch topic).
        scheme: The incoming control scheme.
        gains: Its gains mapping (from config/controllers or inline).
        bumpless: Carry the outgoing command over as an offset decaying with bumpless_tau_s.
        bumpless_tau_s: The offset's time constant [s].
    """

    at_s: float | None
    scheme: str
    gains: dict[str, Any]
    bumpless: bool = False
    bumpless_tau_s: float = DEFAULT_BUMPLESS_TAU_S

    def to_mapping(self) -> dict[str, Any]:
        """The ``switches:`` entry, gains inlined (what a bag embeds)."""
        return {"at_s": None if self.at_s is None else float(self.at_s), "scheme": self.scheme,
                "gains": dict(self.gains), "bumpless": self.bumpless,
                "bumpless_tau_s": float(self.bumpless_tau_s)}


@dataclass(frozen=True)
class ControllerSpec:
    """One controller of an experiment and the actuators it owns.

    Attributes:
        name: Its node name (``controller`` when an experiment has one).
        scheme: Control scheme (module in pkm_ros.core.controllers) from t = 0.
        gains: Gains mapping (from config/controllers or inline).
        actuators: The actuator names it commands; None: every actuator.
        switches: Its hand-overs to other schemes, in time order.
    """

    name: str
    scheme: str
    gains: dict[str, Any]
    actuators: tuple[str, ...] | None = None
    switches: tuple[SwitchSpec, ...] = ()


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
        timing: ``lockstep`` (the plant owns time and waits for every command) or
            ``realtime`` (the plant is paced by the wall clock, `pkm_ros.core.timing`).
        metrics: Metric settings (bands, windows), used by pkm_ros.core.metrics.
        paper: The paper's figures to print beside ours.
        source: File it was read from.
        controllers: Every controller (the first is ``scheme``/``gains``); empty: one
            controller named ``controller`` owning every actuator.
        switches: The single controller's switches (``controllers`` carry their own).
        faults: Injected faults (`pkm_ros.core.faults`), in the run's order.
        fault_seed: The seed every fault's draws derive from.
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
    switches: tuple[SwitchSpec, ...] = ()
    faults: tuple[FaultSpec, ...] = ()
    fault_seed: int = 0

    def controller_specs(self) -> tuple[ControllerSpec, ...]:
        """The experiment's controllers (one owning every actuator unless it lists them)."""
        return self.controllers or (ControllerSpec("controller", self.scheme, self.gains,
                                                   switches=self.switches),)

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

    def with_overrides(self, rate_hz: float | None = None, duration_s: float | None = None,
                       timing: str | None = None) -> Experiment:
        """Copy with a different rate, duration or timing mode, validated (`check_rate_hz`,
        `check_duration_s`, `check_timing`; the run must last at least one control period).

        Raises:
            InvalidValueError: A value breaks its rule; its ``name`` is the field (``rate_hz``,
                ``duration_s`` or ``timing``) and its ``problem`` can be given another name: the
                CLI's flag (``--rate``) or a node's parameter.
            ConfigError: A fault that does not fit the run so changed (`check_faults`).
        """
        changes: dict[str, Any] = {}
        for key, value, check in (("rate_hz", rate_hz, check_rate_hz),
                                  ("duration_s", duration_s, check_duration_s),
                                  ("timing", timing, check_timing)):
            if value is not None:
                try:
                    changes[key] = check(value)
                except InvalidValueError as error:
                    raise InvalidValueError(error.problem, key) from None
        done = replace(self, **changes)
        if done.n_steps < 1:
            raise InvalidValueError(f"must last at least one control period ({done.period_s:g} s "
                                    f"at {done.rate_hz:g} Hz), got {done.duration_s:g}",
                                    "duration_s")
        done.check_faults()
        return done

    def check_faults(self) -> None:
        """The faults fit this run: their windows (at this rate and duration), the timing
        mode (a kill is real time only) and the nodes they name.

        Raises:
            ConfigError: A fault that does not fit, naming where it came from.
        """
        if not self.faults:
            return
        check_windows(self.faults, self.duration_s, self.period_ns)
        check_fault_timing(self.faults, self.timing)
        controllers = [spec.name for spec in self.controller_specs()]
        # a kill takes a controller or the trajectory: the plant is what must stay safe, and
        # a recorder's death loses the record, not control
        check_nodes(self.faults, controllers, ("trajectory",))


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


def with_faults(experiment: Experiment, faults: tuple[FaultSpec, ...], directory: Path
                ) -> Experiment:
    """The experiment with ``faults`` injected after its own (``--fault``), written as
    ``directory/<name>-faults.yaml`` (extending the experiment's own file) and loaded from
    there, so that nodes in other processes, which load the experiment from its file, inject
    them too; rate, duration and timing as ``experiment``'s.

    Raises:
        ConfigError: A fault that does not fit the run (`Experiment.check_faults`).
    """
    assert experiment.source is not None
    combined = replace(experiment, faults=experiment.faults + faults)
    combined.check_faults()
    variant = {"extends": str(experiment.source.resolve()), "name": experiment.name,
               "rate_hz": experiment.rate_hz, "duration_s": experiment.duration_s,
               "timing": experiment.timing,
               "faults": [fault.to_mapping() for fault in combined.faults]}
    path = Path(directory) / f"{experiment.name}-faults.yaml"
    path.write_text(yaml.safe_dump(variant, sort_keys=False), encoding="utf-8")
    return load_experiment(path)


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

    Raises:
        ConfigError: A missing or malformed field, or an unknown key anywhere in the file (its
            sections, its gains, its trajectory), naming the file and the key path.
    """
    path = resolve("experiments", name_or_path)
    data = load_extending(path, "experiments", _inherit)
    where = path.stem
    with naming_file("experiments", path, where):
        check_keys(data, EXPERIMENT_KEYS, where)
        robot = data.get("robot")
        if not isinstance(robot, str) or not robot:
            raise ConfigError(f"{where}.robot: missing")
        rate = _required(data, "rate_hz", where, check_rate_hz)
        duration = _required(data, "duration_s", where, check_duration_s)
        specs = _controller_specs(data, where, duration)
        timing = named(f"{where}.timing", check_timing, data.get("timing", "lockstep"))
        delay = named(f"{where}.command_delay_steps", check_delay_steps,
                      data.get("command_delay_steps", 0))
        trajectory = section(data, "trajectory", where)
        from pkm_ros.core.trajectories import check_trajectory_keys

        check_trajectory_keys(trajectory, f"{where}.trajectory")
        faults = parse_faults(data.get("faults"), f"{where}.faults", duration)
        fault_seed = named(f"{where}.fault_seed", check_seed, data.get("fault_seed", 0))
        metrics = data.get("metrics") or {}
        if not isinstance(metrics, dict):
            raise ConfigError(f"{where}.metrics: expected a mapping")
        check_keys(metrics, METRICS_KEYS, f"{where}.metrics")
    experiment = Experiment(
        name=str(data.get("name", where)),
        robot=robot,
        scheme=specs[0].scheme,
        gains=dict(specs[0].gains),
        trajectory=embed_program(trajectory, f"{where}.trajectory"),
        rate_hz=rate,
        duration_s=duration,
        command_delay_steps=delay,
        timing=timing,
        metrics=dict(metrics),
        paper=dict(data.get("paper") or {}),
        source=path,
        controllers=specs if data.get("controllers") is not None else (),
        switches=specs[0].switches if data.get("controllers") is None else (),
        faults=faults,
        fault_seed=fault_seed,
    )
    with naming_file("experiments", path, where):
        experiment.check_faults()
    return experiment


def shipped_name(experiment: Experiment) -> str | None:
    """The experiment's name when it is that of config/experiments (found by name wherever
    pkm is installed: another clone, a container), else None."""
    if experiment.source is None:
        return None
    try:
        same = resolve("experiments", experiment.name).resolve() == experiment.source.resolve()
    except (OSError, ConfigError):
        return None
    return experiment.name if same else None


def _required(data: dict[str, Any], key: str, where: str, check: Any) -> Any:
    """``check(data[key])``, naming ``where.key`` (missing, or breaking the rule)."""
    if key not in data:
        raise ConfigError(f"{where}.{key}: missing")
    value = data[key]
    if isinstance(value, str):  # PyYAML (YAML 1.1) reads 1.0e8 as a string
        with contextlib.suppress(ValueError):
            value = float(value)
    return named(f"{where}.{key}", check, value)


def _scheme_and_gains(data: dict[str, Any], where: str) -> tuple[str, dict[str, Any]]:
    """An entry's ``scheme`` and ``gains`` (a config/controllers name or a mapping), its gains
    file resolved and every gains key checked against the scheme."""
    scheme = data.get("scheme")
    if not isinstance(scheme, str) or not scheme:
        raise ConfigError(f"{where}.scheme: missing")
    from pkm_ros.core.controllers import check_gain_keys

    gains = data.get("gains")
    if isinstance(gains, str):
        gains_path = resolve("controllers", gains)
        gains_file = load_yaml(gains_path)
        with naming_file("controllers", gains_path, gains_path.stem):
            check_keys(gains_file, GAINS_FILE_KEYS, gains_path.stem)
            if gains_file.get("scheme") not in (None, scheme):
                raise ConfigError(
                    f"{where}.gains: {gains_path.name} is for scheme "
                    f"'{gains_file.get('scheme')}', not '{scheme}'")
            gains = section(gains_file, "gains", gains_path.stem)
            check_gain_keys(scheme, gains, f"{gains_path.stem}.gains")
    elif isinstance(gains, dict):
        check_gain_keys(scheme, gains, f"{where}.gains")
    else:
        raise ConfigError(f"{where}.gains: expected a controller config name or a mapping")
    return scheme, dict(gains)


def _switches(data: Any, where: str, duration_s: float) -> tuple[SwitchSpec, ...]:
    """A controller's ``switches:`` list: each a scheme, its gains and a time in (0,
    duration_s) later than the one before (or none: a stage switched to only on request),
    optionally bumpless."""
    if data is None:
        return ()
    if not isinstance(data, list) or not data:
        raise ConfigError(f"{where}: expected a non-empty list of {{at_s, scheme, gains}}")
    switches: list[SwitchSpec] = []
    for i, entry in enumerate(data):
        here = f"{where}[{i}]"
        if not isinstance(entry, dict):
            raise ConfigError(f"{here}: expected a mapping with at_s, scheme and gains")
        check_keys(entry, SWITCH_KEYS, here)
        scheme, gains = _scheme_and_gains(entry, here)
        at_s = None if entry.get("at_s") is None else \
            _required(entry, "at_s", here, lambda v: float(checked_number(v, above=0.0)))
        timed = [switch.at_s for switch in switches if switch.at_s is not None]
        if at_s is not None and at_s >= duration_s:
            raise ConfigError(f"{here}.at_s: {at_s:g} s is not before the end of the run "
                              f"(duration_s {duration_s:g} s)")
        if at_s is not None and timed and at_s <= timed[-1]:
            raise ConfigError(f"{here}.at_s: {at_s:g} s is not after the previous switch "
                              f"({timed[-1]:g} s)")
        bumpless = entry.get("bumpless", False)
        if not isinstance(bumpless, bool):
            raise ConfigError(f"{here}.bumpless: expected true or false, got {bumpless!r}")
        tau = named(f"{here}.bumpless_tau_s", lambda v: float(checked_number(v, above=0.0)),
                    entry.get("bumpless_tau_s", DEFAULT_BUMPLESS_TAU_S))
        switches.append(SwitchSpec(at_s, scheme, gains, bumpless, tau))
    return tuple(switches)


def _controller_spec(data: Any, where: str, name: str, listed: bool,
                     duration_s: float) -> ControllerSpec:
    """One ``{scheme, gains[, name, actuators, switches]}`` entry, its gains files resolved."""
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping with scheme and gains")
    check_keys(data, CONTROLLER_KEYS, where)
    scheme, gains = _scheme_and_gains(data, where)
    switches = _switches(data.get("switches"), f"{where}.switches", duration_s)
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
    return ControllerSpec(name, scheme, gains,
                          tuple(actuators) if actuators is not None else None, switches)


def _controller_specs(data: dict[str, Any], where: str,
                      duration_s: float) -> tuple[ControllerSpec, ...]:
    """``controller:`` (one, every actuator) or ``controllers:`` (a list of disjoint ones;
    which actuators exist is checked against the robot when the run is built)."""
    one, several = data.get("controller") is not None, data.get("controllers") is not None
    if not (one or several):
        raise ConfigError(f"{where}.controller: missing (or controllers: for several)")
    if one and several:
        raise ConfigError(f"{where}: give controller: or controllers:, not both")
    if one:
        return (_controller_spec(data["controller"], f"{where}.controller", "controller",
                                 False, duration_s),)
    listed = data["controllers"]
    if not isinstance(listed, list) or not listed:
        raise ConfigError(f"{where}.controllers: expected a non-empty list")
    specs = tuple(_controller_spec(entry, f"{where}.controllers[{i}]", f"controller{i}", True,
                                   duration_s) for i, entry in enumerate(listed))
    names = [spec.name for spec in specs]
    for spec in specs:
        if names.count(spec.name) > 1:
            raise ConfigError(f"{where}.controllers: two controllers are named {spec.name}")
    owned = [a for spec in specs for a in spec.actuators or ()]
    for actuator in owned:
        if owned.count(actuator) > 1:
            raise ConfigError(f"{where}.controllers: actuator {actuator} is claimed twice")
    return specs


# -- the size of a run, checked before it starts -------------------------------------------------
def available_memory_bytes() -> int | None:
    """Memory the system can give a new run [bytes]: ``MemAvailable`` of /proc/meminfo (Linux),
    else the free physical pages (``os.sysconf``), else None (unknown: no memory check)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as stream:
            for line in stream:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None


def record_row_floats(robot: Robot, plant: Plant, controller_states: int = 0) -> int:
    """float64 columns of one recorded step, as `pkm_ros.core.simulate` stores a RunRecord
    row (and `pkm_ros.bags.reader` reads one back): the time and loop-closure gap (2); encoder,
    command, joint reference position and velocity, truth position and velocity, effort
    (7 per actuator); task reference and truth pose (2 per task coordinate); the plant's
    effort channels (motor currents, internal forces, wrenches); the controllers' states."""
    from pkm_interfaces_py.channels import plant_effort_channels

    n_act, n_task = robot.n_actuators, len(robot.task_names)
    channels = sum(len(getattr(plant, c.names)) * len(c.record) for c in plant_effort_channels())
    return 2 + 7 * n_act + 2 * n_task + channels + controller_states


def trajectory_bytes(trajectory: ReferenceTrajectory) -> int:
    """Bytes of the numpy arrays a trajectory holds (a G-code path's points and spline
    coefficients; the analytic trajectories hold next to nothing)."""
    total = 0
    for value in vars(trajectory).values():
        items = value if isinstance(value, (list, tuple)) else (value,)
        total += sum(item.nbytes for item in items if isinstance(item, np.ndarray))
    return total


def predicted_run_bytes(experiment: Experiment, row_floats: int, held_bytes: int = 0) -> int:
    """Memory a run is predicted to fill: (n_steps + 1) rows x ``row_floats`` x 8 bytes, plus
    ``held_bytes`` (the trajectory held in memory)."""
    return (experiment.n_steps + 1) * row_floats * FLOAT_BYTES + held_bytes


def check_run_fits(experiment: Experiment, robot: Robot | None = None,
                   plant: Plant | None = None, trajectory: ReferenceTrajectory | None = None,
                   controller_states: int | None = None, available: int | None = None) -> None:
    """Refuse a run predicted (`predicted_run_bytes`) to fill more than MEMORY_SHARE of the
    available memory, before it starts: what ``pkm run`` (every layout) and every node call.
    The robot, plant and controllers not given are built from the experiment (milliseconds);
    the trajectory is counted only if given (building a G-code path takes a quarter second,
    for kilobytes).

    Args:
        experiment: The run.
        robot: Its robot.
        plant: Its plant (the recorded effort channels).
        trajectory: Its trajectory (the memory it holds).
        controller_states: Internal-state columns its controllers record.
        available: Available memory [bytes]; default `available_memory_bytes`.

    Raises:
        ConfigError: The prediction exceeds the share (the message gives the figures).
    """
    available = available_memory_bytes() if available is None else available
    if available is None:
        return
    from pkm_ros.core.plant.assembly import build_plant
    from pkm_ros.core.robots import load_robot

    robot = robot or load_robot(experiment.robot)
    plant = plant or build_plant(robot)
    if controller_states is None:
        from pkm_ros.core.controllers import build_slots

        slots = build_slots(experiment.controller_specs(), robot, experiment.period_s)
        controller_states = sum(len(s.controller.internal_state_names()) for s in slots)
    row = record_row_floats(robot, plant, controller_states)
    held = trajectory_bytes(trajectory) if trajectory is not None else 0
    need = predicted_run_bytes(experiment, row, held)
    if need > MEMORY_SHARE * available:
        raise ConfigError(
            f"{experiment.name}: the run would fill {need / 1e9:.3g} GB ({experiment.n_steps + 1}"
            f" steps x {row * FLOAT_BYTES} recorded bytes + {held} trajectory bytes), more than "
            f"half of the {available / 1e9:.3g} GB available; lower the rate or shorten the "
            "duration")
