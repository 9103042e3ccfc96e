"""Read a run's rosbag2 bag back into a RunRecord (rosbags only: no rclpy needed).

Rows are the encoder-state stamps; every other topic is matched to them by stamp, and a
sample re-published for liveness (same stamp twice) counts once.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import Reader, ReaderError
from rosbags.typesys import Stores, get_typestore

from pkm_interfaces_py import channels, topics
from pkm_interfaces_py.task_pose import position_quaternion_to_task
from pkm_ros.core.errors import PkmError
from pkm_ros.core.record import RunRecord

NS = 1_000_000_000


class BagError(PkmError):
    """A path is not a readable pkm bag."""


REINDEX_HINT = "python -m pkm_ros.bags.recovery reindex"


def open_reader(path: Path) -> Reader:
    """Open a bag directory, turning rosbags' errors into one-line BagErrors.

    A directory holding a storage file but no metadata.yaml is a bag whose recorder was
    killed: the error says how to recover it.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f"bag not found: {path}")
    if not path.is_dir():
        raise BagError(f"{path} is not a rosbag2 bag (a bag is a directory with metadata.yaml)")
    if not (path / "metadata.yaml").is_file():
        if any(path.glob("*.mcap")) or any(path.glob("*.db3")):
            raise BagError(f"bag {path} was not closed (its recorder was killed?): recover its "
                           f"complete chunks with `{REINDEX_HINT} {path}`")
        raise BagError(f"{path} is not a rosbag2 bag (no metadata.yaml)")
    try:
        reader = Reader(path)
        reader.open()
    except Exception as error:  # rosbags raises several unrelated types for broken bags
        message = " ".join(str(error).split())
        raise BagError(f"cannot read bag {path}: {message} (a bag cut short keeps its "
                       f"complete chunks: `{REINDEX_HINT} {path}`)") from None
    return reader


def messages(reader: Reader, connections: list) -> Iterator[tuple[object, int, bytes]]:
    """``reader.messages`` with damage found while reading turned into a one-line BagError."""
    try:
        yield from reader.messages(connections=connections)
    except (ReaderError, EOFError, ValueError, struct.error) as error:
        message = " ".join(str(error).split())
        raise BagError(f"bag {reader.path} is damaged: {message}") from None


def custom_data(path: Path) -> dict[str, str]:
    """The bag's custom metadata (pkm stores the experiment and robot there)."""
    reader = open_reader(path)
    try:
        return dict(reader.storage.metadata.custom or {})
    finally:
        reader.close()


def read_record(path: Path, task_names: tuple[str, ...], command_kind: str) -> RunRecord:
    """Decode a bag's loop topics into a RunRecord."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    commands = {topics.command_topic(command_kind),
                *topics.LEGACY_COMMAND_TOPICS.get(command_kind, ())}
    forward = topics.forward_command_topic(command_kind)
    wanted = {topics.ENCODER_STATE, *commands, forward, topics.REFERENCE_JOINT,
              topics.REFERENCE_TASK,
              topics.TRUTH_POSE, topics.TRUTH_TASK, topics.TRUTH_ACTUATORS, topics.DIAGNOSTICS,
              topics.CONTROLLER_STATE, *topics.TRUTH_CHANNELS}
    command_parts: dict[int, list[object]] = {}  # stamp -> command messages (by name)
    status: dict[str, str] = {}
    per_topic: dict[str, dict[int, object]] = {name: {} for name in wanted}
    names: tuple[str, ...] = ()
    state_names: tuple[str, ...] = ()
    effort_channels = channels.plant_effort_channels()
    entries = {c.topic: () for c in effort_channels}  # names of each channel's values
    reader = open_reader(path)
    try:
        connections = [c for c in reader.connections if c.topic in wanted]
        for connection, bag_ns, raw in messages(reader, connections):
            msg = typestore.deserialize_cdr(raw, connection.msgtype)
            store = per_topic[connection.topic]
            if connection.topic == topics.DIAGNOSTICS:
                status.update(plant_final_status(msg))
            elif connection.topic == forward:  # stampless: the recorder's step is its time
                command_parts.setdefault(bag_ns, []).append(msg)
            elif connection.topic in commands:
                t = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
                command_parts.setdefault(t, []).append(msg)
            elif connection.topic in (topics.REFERENCE_JOINT, topics.REFERENCE_TASK):
                t0 = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
                for point in msg.points:
                    t = t0 + point.time_from_start.sec * NS + point.time_from_start.nanosec
                    store.setdefault(t, point)
            else:
                t = msg.header.stamp.sec * NS + msg.header.stamp.nanosec
                store.setdefault(t, msg)
                if connection.topic == topics.ENCODER_STATE and not names:
                    names = tuple(msg.name)
                if connection.topic == topics.CONTROLLER_STATE and not state_names:
                    state_names = tuple(msg.name)
                if connection.topic in entries and not entries[connection.topic]:
                    entries[connection.topic] = tuple(msg.name)
    finally:
        reader.close()
    stamps = sorted(per_topic[topics.ENCODER_STATE])
    if not stamps:
        raise BagError(f"bag {path} holds no {topics.ENCODER_STATE} messages")

    def rows(topic: str, field: str, width: int) -> np.ndarray:
        out = np.full((len(stamps), width), np.nan)
        store = per_topic[topic]
        for i, t in enumerate(stamps):
            msg = store.get(t)
            if msg is not None and len(getattr(msg, field)):
                out[i] = getattr(msg, field)
        return out

    n_act, n_task = len(names), len(task_names)
    truth_X = np.full((len(stamps), n_task), np.nan)
    tasks = per_topic[topics.TRUTH_TASK]
    for i, t in enumerate(stamps):
        pose, task = per_topic[topics.TRUTH_POSE].get(t), tasks.get(t)
        if task is not None:  # every coordinate (robots whose task a pose cannot hold)
            truth_X[i] = task.position
        elif pose is not None:
            p, o = pose.pose.position, pose.pose.orientation
            truth_X[i] = position_quaternion_to_task(task_names, (p.x, p.y, p.z),
                                                     (o.x, o.y, o.z, o.w))
    effort = rows(topics.TRUTH_ACTUATORS, "effort", n_act)
    return RunRecord(
        t_s=np.array(stamps, dtype=float) * 1e-9,
        encoder=rows(topics.ENCODER_STATE, "position", n_act),
        command=command_rows(stamps, command_parts, names),
        reference_q=rows(topics.REFERENCE_JOINT, "positions", n_act),
        reference_q_dot=rows(topics.REFERENCE_JOINT, "velocities", n_act),
        reference_X=rows(topics.REFERENCE_TASK, "positions", n_task),
        truth_X=truth_X,
        truth_q=rows(topics.TRUTH_ACTUATORS, "position", n_act),
        truth_q_dot=rows(topics.TRUTH_ACTUATORS, "velocity", n_act),
        effort=effort,
        loop_gap_m=np.full(len(stamps), float(status.get("max_loop_closure_gap_m", "nan"))),
        actuator_names=names,
        task_names=task_names,
        status=status,
        controller_state=rows(topics.CONTROLLER_STATE, "position", len(state_names)),
        controller_state_names=state_names,
        **{attribute: rows(c.topic, field, len(entries[c.topic]))
           for c in effort_channels for attribute, field in c.record.items()},
        **{c.names: entries[c.topic] for c in effort_channels
           if c.names in RunRecord.__dataclass_fields__},
    )


def command_rows(stamps: list[int], parts: dict[int, list[Any]],
                 names: tuple[str, ...]) -> np.ndarray:
    """The command of each stamp, assembled by actuator name from the messages of every
    controller (the first value of an actuator at a stamp counts, as in the plant; a
    Float64MultiArray names every actuator, in order); NaN where no message set it."""
    out = np.full((len(stamps), len(names)), np.nan)
    column = {name: j for j, name in enumerate(names)}
    for i, t in enumerate(stamps):
        for msg in parts.get(t, ()):
            pairs = zip(names, msg.data) if hasattr(msg, "data") else zip(msg.name, msg.effort)
            for name, value in pairs:
                j = column.get(name)
                if j is not None and np.isnan(out[i, j]):
                    out[i, j] = value
    return out


def plant_final_status(msg: object) -> dict[str, str]:
    """The plant's end-of-run status (level, message, summary values), or {} for others."""
    for status in msg.status:  # type: ignore[attr-defined]
        if topics.is_run_end(status.name, status.message, status.level):
            values = {kv.key: kv.value for kv in status.values}
            return {"level": "OK" if status.level == 0 else "ERROR", "message": status.message,
                    **values}
    return {}
