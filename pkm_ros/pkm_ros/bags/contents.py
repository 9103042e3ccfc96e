"""What a bag knows without ROS: its experiment, its topics, its report, command comparison.

Pure Python (rosbags, no rclpy): ``pkm report`` runs entirely here; ``pkm replay`` and
``pkm regress`` (pkm_ros.nodes) read bags through these helpers.

The recorder stores the experiment as run (``pkm/experiment_yaml``: robot, scheme, gains
inlined, trajectory, rate and duration after CLI overrides) beside its file path
(``pkm/experiment``) and the robot name (``pkm/robot``). `bag_experiment` prefers the
embedded text, so a bag stays usable after the config files change or move.
"""

from __future__ import annotations

import os
import struct
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from pkm_interfaces_py import topics
from pkm_interfaces_py.cdr import stamp_ns
from pkm_interfaces_py.channels import CONTRACT_VERSION
from pkm_ros.bags.reader import BagError, custom_data, messages, open_reader
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.experiment import Experiment, SwitchSpec, load_experiment, shipped_name

EXPERIMENT_PATH = "pkm/experiment"
EXPERIMENT_YAML = "pkm/experiment_yaml"
ROBOT = "pkm/robot"
CONTRACT = "pkm/contract_version"  # the wire contract the bag was recorded under
NS = 1_000_000_000


# -- the experiment inside a bag --------------------------------------------------------------
def _switches(switches: tuple[SwitchSpec, ...]) -> dict[str, Any]:
    """A controller mapping's ``switches`` entry, none without switches."""
    return {"switches": [switch.to_mapping() for switch in switches]} if switches else {}


def embedded_experiment_yaml(experiment: Experiment) -> str:
    """The experiment as run, as a self-contained YAML document (gains inlined)."""
    robot = experiment.robot
    if robot.endswith((".yaml", ".yml")) or os.sep in robot:
        robot = str(Path(robot).resolve())
    data = {
        "name": experiment.name,
        "robot": robot,
        **({"controllers": [{"name": s.name, "scheme": s.scheme, "gains": dict(s.gains),
                             "actuators": list(s.actuators or ()), **_switches(s.switches)}
                            for s in experiment.controllers]} if experiment.controllers else
           {"controller": {"scheme": experiment.scheme, "gains": dict(experiment.gains),
                           **_switches(experiment.switches)}}),
        "trajectory": dict(experiment.trajectory),
        "rate_hz": float(experiment.rate_hz),
        "duration_s": float(experiment.duration_s),
        "command_delay_steps": int(experiment.command_delay_steps),
        "timing": experiment.timing,
        # a bag without faults embeds what it did before faults existed (byte for byte)
        **({"faults": [fault.to_mapping() for fault in experiment.faults],
            "fault_seed": int(experiment.fault_seed)} if experiment.faults else {}),
        "metrics": dict(experiment.metrics),
        "paper": dict(experiment.paper),
    }
    origin = shipped_name(experiment) or (
        str(experiment.source.resolve()) if experiment.source is not None else "")
    source = f" from {origin}" if origin else ""
    return (f"# Embedded by the pkm recorder{source}, as run (overrides applied, gains "
            f"inlined).\n" + yaml.safe_dump(data, sort_keys=False, default_flow_style=None))


def experiment_custom_data(experiment: Experiment, robot_name: str) -> dict[str, str]:
    """The rosbag2 custom data the recorder stores: a shipped experiment by name (so that a
    bag does not depend on where pkm is installed), another by its absolute path."""
    path = shipped_name(experiment) or (
        str(experiment.source.resolve()) if experiment.source is not None else "")
    return {EXPERIMENT_PATH: path, ROBOT: robot_name,
            EXPERIMENT_YAML: embedded_experiment_yaml(experiment),
            CONTRACT: CONTRACT_VERSION}


def bag_experiment(bag: Path, workdir: Path) -> tuple[Experiment, Path]:
    """The experiment a bag was recorded from, and a YAML file of it (for node parameters).

    The embedded YAML is preferred; else the recorded file path, with rate and duration
    taken from the plant's end-of-run status in the bag.

    Args:
        bag: Bag directory.
        workdir: Where to write the experiment YAML.

    Raises:
        BagError: The bag names no experiment, or only a file that no longer exists.
    """
    data = custom_data(bag)
    text = data.get(EXPERIMENT_YAML)
    if text:
        try:
            name = yaml.safe_load(text).get("name", "experiment")
        except (yaml.YAMLError, AttributeError):
            raise BagError(f"bag {bag}: custom_data {EXPERIMENT_YAML} is not valid YAML") \
                from None
        path = Path(workdir) / f"{name}.yaml"
        path.write_text(text, encoding="utf-8")
        return load_experiment(path), path
    source = data.get(EXPERIMENT_PATH)
    if not source:
        raise BagError(f"bag {bag} names no experiment (custom_data {EXPERIMENT_PATH} is "
                       "missing): was it recorded by pkm?")
    named = Path(source).suffix not in (".yaml", ".yml") and os.sep not in source
    if not named and not Path(source).is_file():
        raise BagError(f"bag {bag}: its experiment file {source} no longer exists (and the "
                       "bag embeds no copy)")
    try:
        experiment = load_experiment(source)
    except ConfigError as error:
        raise BagError(f"bag {bag}: its experiment {source}: {error}") from None
    status = final_status(bag)
    steps, final = int(status.get("steps", "0")), int(status.get("final_stamp_ns", "0"))
    if steps > 0 and final > 0:
        experiment = experiment.with_overrides(rate_hz=steps * 1e9 / final, duration_s=final / NS)
    return experiment, Path(source)


def final_status(bag: Path) -> dict[str, str]:
    """The plant's end-of-run status in the bag ({} if the run never ended)."""
    from rosbags.typesys import Stores, get_typestore

    from pkm_ros.bags.reader import plant_final_status

    typestore = get_typestore(Stores.ROS2_JAZZY)
    status: dict[str, str] = {}
    reader = open_reader(bag)
    try:
        connections = [c for c in reader.connections if c.topic == topics.DIAGNOSTICS]
        for connection, _, raw in messages(reader, connections):
            status.update(plant_final_status(typestore.deserialize_cdr(raw, connection.msgtype)))
    finally:
        reader.close()
    return status


# -- topics and streams -----------------------------------------------------------------------
@dataclass(frozen=True)
class BagTopic:
    """A topic of a bag.

    Attributes:
        name: Topic name.
        msgtype: rosbag2 type string.
        count: Messages recorded.
        qos: Offered QoS profiles (rosbags Qos records).
    """

    name: str
    msgtype: str
    count: int
    qos: tuple[Any, ...]


def bag_topics(bag: Path) -> list[BagTopic]:
    """The topics of a bag, in its metadata order."""
    reader = open_reader(bag)
    try:
        return [BagTopic(c.topic, c.msgtype, c.msgcount,
                         tuple(getattr(c.ext, "offered_qos_profiles", ()) or ()))
                for c in reader.connections]
    finally:
        reader.close()


def select_topics(bag: Path, wanted: list[str] | None) -> list[BagTopic]:
    """The bag's topics named in ``wanted`` (all if None); an unknown name is a BagError."""
    available = bag_topics(bag)
    if not wanted:
        return available
    names = {t.name for t in available}
    unknown = [name for name in wanted if name not in names]
    if unknown:
        raise BagError(f"topic {', '.join(unknown)} is not in bag {bag} (its topics: "
                       f"{', '.join(sorted(names))})")
    return [t for t in available if t.name in wanted]


def iter_raw(bag: Path, names: set[str]) -> Iterator[tuple[str, int, bytes]]:
    """(topic, bag time [ns], raw CDR bytes) of the named topics, in bag-time order."""
    reader = open_reader(bag)
    try:
        connections = [c for c in reader.connections if c.topic in names]
        if not connections:
            return  # (no connections asks rosbags for every message)
        for connection, t_ns, raw in messages(reader, connections):
            yield connection.topic, t_ns, raw
    finally:
        reader.close()


def recorded_switches(bag: Path, controller_name: str) -> list[tuple[int, int]]:
    """(stamp [ns], stage) of each switch controller ``controller_name`` said it made
    (`topics.switch_events_topic`: a std_msgs/Header whose frame_id is the stage index)."""
    switches = []
    for _, _, raw in iter_raw(bag, {topics.switch_events_topic(controller_name)}):
        (length,) = struct.unpack_from("<I", raw, 12)  # frame_id after the 8-byte stamp
        switches.append((stamp_ns(raw), int(bytes(raw[16:16 + length - 1]).decode())))
    return switches


# -- pkm report ------------------------------------------------------------------------------
