"""The per-step loop messages serialized in place: fixed-layout CDR with numpy views.

A loop message's layout never changes within a run (same joint names, same field lengths),
so each publisher keeps one preallocated CDR buffer (little-endian, XCDR1 plain encapsulation,
what rmw_fastrtps and rmw_cyclonedds put on the wire) and overwrites only the stamp and the
float64 fields. Publishing those bytes (``Publisher.publish(bytes)``) skips rclpy's
Python-to-C message conversion, the largest part of a publish, and the same bytes are what an
in-process recorder writes to the bag. tests/unit/interfaces/test_cdr.py checks every writer
bitwise against ``rclpy.serialization.serialize_message``.

No ROS import: the layouts are computed here, so this module also runs where rclpy is absent.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pkm_interfaces_py.task_pose import SLOTS, slot_indices, zyx_quaternion

_ENCAPSULATION_CDR_LE = b"\x00\x01\x00\x00"
_HEADER_BYTES = len(_ENCAPSULATION_CDR_LE)
STAMP = struct.Struct("<iI")
"""A loop message's first field (header.stamp or Clock.clock), at offset 4 of its bytes."""
NS_PER_S = 1_000_000_000


def stamp_ns(data: bytes | memoryview, offset: int = _HEADER_BYTES) -> int:
    """The stamp [ns] of a serialized loop message (every one starts with a Time, at
    ``offset``: a MarkerArray's first marker has its own after the sequence length)."""
    sec, nanosec = STAMP.unpack_from(data, offset)
    return sec * NS_PER_S + nanosec


class _Layout:
    """Appends CDR fields to a buffer; alignment counts from the end of the encapsulation."""

    def __init__(self) -> None:
        self.buffer = bytearray(_ENCAPSULATION_CDR_LE)

    def _align(self, size: int) -> None:
        self.buffer += bytes(-(len(self.buffer) - _HEADER_BYTES) % size)

    def stamp(self, t_ns: int = 0) -> int:
        """A builtin_interfaces/Time (or Duration: the same layout); returns its offset."""
        self._align(4)
        offset = len(self.buffer)
        self.buffer += STAMP.pack(*divmod(int(t_ns), NS_PER_S))
        return offset

    def int32s(self, *values: int) -> None:
        """int32 fields."""
        self._align(4)
        self.buffer += struct.pack(f"<{len(values)}i", *values)

    def float32s(self, *values: float) -> None:
        """float32 fields."""
        self._align(4)
        self.buffer += struct.pack(f"<{len(values)}f", *values)

    def octet(self, value: int) -> None:
        """A byte / uint8 (no alignment)."""
        self.buffer.append(value)

    def count(self, n: int) -> None:
        """The length of a sequence of structs (their fields follow)."""
        self._align(4)
        self.buffer += struct.pack("<I", n)

    def string(self, text: str) -> None:
        """A string: uint32 length including the NUL, the UTF-8 bytes, the NUL."""
        data = text.encode() + b"\x00"
        self._align(4)
        self.buffer += struct.pack("<I", len(data)) + data

    def strings(self, texts: Sequence[str]) -> None:
        """A string[] sequence."""
        self._align(4)
        self.buffer += struct.pack("<I", len(texts))
        for text in texts:
            self.string(text)

    def doubles(self, count: int, sequence: bool = True, values: np.ndarray | None = None) -> int:
        """``count`` float64 (a float64[] sequence, or inline fields), zero or ``values``;
        returns their offset."""
        if sequence:
            self._align(4)
            self.buffer += struct.pack("<I", count)
        if count:
            self._align(8)
        offset = len(self.buffer)
        self.buffer += bytes(8 * count) if values is None else \
            np.ascontiguousarray(values, dtype="<f8").tobytes()
        return offset

    def points(self, points_m: np.ndarray) -> None:
        """A geometry_msgs/Point[] sequence from (n, 3) values."""
        values = np.ascontiguousarray(points_m, dtype="<f8").reshape(-1, 3)
        self.count(values.shape[0])
        if values.size:
            self.doubles(values.size, sequence=False, values=values.ravel())

    def view(self, offset: int, count: int) -> np.ndarray:
        """A writable float64 view of ``count`` values at ``offset`` (call after the last field:
        the buffer must not grow once viewed)."""
        return np.frombuffer(self.buffer, dtype="<f8", count=count, offset=offset)


class _StampedCdr:
    """A serialized message that starts with a header stamp (or is a Clock)."""

    def __init__(self, layout: _Layout, stamp_offset: int) -> None:
        self._buffer = layout.buffer
        self._stamp_offset = stamp_offset

    def set_stamp(self, t_ns: int) -> None:
        """Write the stamp [ns]."""
        sec, nanosec = divmod(int(t_ns), NS_PER_S)
        STAMP.pack_into(self._buffer, self._stamp_offset, sec, nanosec)


def _header(layout: _Layout, frame_id: str, t_ns: int = 0) -> int:
    offset = layout.stamp(t_ns)
    layout.string(frame_id)
    return offset


class JointStateCdr(_StampedCdr):
    """sensor_msgs/msg/JointState with fixed names and field lengths."""

    def __init__(self, names: Sequence[str], n_position: int, n_velocity: int = 0,
                 n_effort: int = 0, frame_id: str = "") -> None:
        layout = _Layout()
        stamp = _header(layout, frame_id)
        layout.strings(names)
        offsets = [layout.doubles(n) for n in (n_position, n_velocity, n_effort)]
        super().__init__(layout, stamp)
        self.position, self.velocity, self.effort = (
            layout.view(offset, n) for offset, n in zip(offsets, (n_position, n_velocity,
                                                                    n_effort)))

    def serialize(self, t_ns: int, position: np.ndarray | None = None,
                  velocity: np.ndarray | None = None, effort: np.ndarray | None = None) -> bytes:
        """Stamp, overwrite the fields given (others keep their values) and return the bytes."""
        self.set_stamp(t_ns)
        if position is not None:
            self.position[:] = position
        if velocity is not None:
            self.velocity[:] = velocity
        if effort is not None:
            self.effort[:] = effort
        return bytes(self._buffer)


class PoseStampedCdr(_StampedCdr):
    """geometry_msgs/msg/PoseStamped of a task pose (convention of task_pose)."""

    def __init__(self, task_names: Sequence[str], frame_id: str = "") -> None:
        layout = _Layout()
        stamp = _header(layout, frame_id)
        offset = layout.doubles(7, sequence=False)  # position x y z, orientation x y z w
        super().__init__(layout, stamp)
        self._values = layout.view(offset, 7)
        self._task_index, self._slot_index = slot_indices(task_names)
        self._slots = np.zeros(len(SLOTS))

    def serialize(self, t_ns: int, X: np.ndarray) -> bytes:
        """Stamp and write task pose X; return the bytes."""
        self.set_stamp(t_ns)
        slots = self._slots
        slots[self._slot_index] = X[self._task_index]
        self._values[:3] = slots[:3]
        self._values[3:] = zyx_quaternion(*slots[3:].tolist())
        return bytes(self._buffer)


class TwistStampedCdr(_StampedCdr):
    """geometry_msgs/msg/TwistStamped of task velocities (rates of roll/pitch/yaw placed as
    angular x/y/z; theta_z as yaw)."""

    def __init__(self, task_names: Sequence[str], frame_id: str = "") -> None:
        layout = _Layout()
        stamp = _header(layout, frame_id)
        offset = layout.doubles(6, sequence=False)  # linear x y z, angular x y z
        super().__init__(layout, stamp)
        self._values = layout.view(offset, 6)
        self._task_index, self._slot_index = slot_indices(task_names)

    def serialize(self, t_ns: int, X_dot: np.ndarray) -> bytes:
        """Stamp and write task velocities X_dot; return the bytes."""
        self.set_stamp(t_ns)
        self._values[self._slot_index] = X_dot[self._task_index]
        return bytes(self._buffer)


class WrenchStampedCdr(_StampedCdr):
    """geometry_msgs/msg/WrenchStamped: force x y z [N], torque x y z [N*m] in ``frame_id``."""

    def __init__(self, frame_id: str) -> None:
        layout = _Layout()
        stamp = _header(layout, frame_id)
        offset = layout.doubles(6, sequence=False)
        super().__init__(layout, stamp)
        self._values = layout.view(offset, 6)

    def serialize(self, t_ns: int, wrench: np.ndarray) -> bytes:
        """Stamp and write (fx, fy, fz, mx, my, mz); return the bytes."""
        self.set_stamp(t_ns)
        self._values[:] = wrench
        return bytes(self._buffer)


class ClockCdr(_StampedCdr):
    """rosgraph_msgs/msg/Clock."""

    def __init__(self) -> None:
        layout = _Layout()
        super().__init__(layout, layout.stamp())

    def serialize(self, t_ns: int) -> bytes:
        """The clock at t_ns."""
        self.set_stamp(t_ns)
        return bytes(self._buffer)


def trajectory_chunk(names: Sequence[str], t0_ns: int, period_ns: int, positions: np.ndarray,
                     velocities: np.ndarray, accelerations: np.ndarray) -> bytes:
    """trajectory_msgs/msg/JointTrajectory: header.stamp = t0, point i (row i of the arrays)
    at time_from_start = i * period."""
    layout = _Layout()
    _header(layout, "", t0_ns)
    layout.strings(names)
    layout.count(positions.shape[0])
    for i in range(positions.shape[0]):
        for values in (positions[i], velocities[i], accelerations[i]):
            layout.doubles(values.size, values=values)
        layout.doubles(0)  # effort
        layout.stamp(i * period_ns)  # time_from_start (a Duration)
    return bytes(layout.buffer)


def header(t_ns: int, frame_id: str) -> bytes:
    """std_msgs/msg/Header: a stamp and a frame id (a controller's switch events), padded."""
    layout = _Layout()
    _header(layout, frame_id, t_ns)
    return padded(bytes(layout.buffer))


def diagnostic(node_name: str, level: bytes, message: str,
               values: dict[str, str] | None = None, t_ns: int = 0) -> bytes:
    """diagnostic_msgs/msg/DiagnosticArray with one status (level: DiagnosticStatus.OK, ...)."""
    layout = _Layout()
    _header(layout, "", t_ns)
    layout.count(1)
    layout.octet(level[0] if isinstance(level, bytes) else int(level))
    for text in (node_name, message, ""):  # name, message, hardware_id
        layout.string(text)
    items = list((values or {}).items())
    layout.count(len(items))
    for key, value in items:
        layout.string(key)
        layout.string(str(value))
    return padded(bytes(layout.buffer))


def padded(data: bytes) -> bytes:
    """``data`` with zeros up to a multiple of 4 bytes, as a DDS reader receives it (Fast DDS
    pads every serialized payload so): what this process records of its own publisher is
    then byte for byte what a recorder in another process records."""
    return data + bytes(-len(data) % 4)


@dataclass(frozen=True)
class MarkerSpec:
    """The fields of one visualization_msgs/Marker that vary (the rest are zero or empty).

    Attributes:
        ns: Namespace.
        marker_id: Id, unique in its namespace.
        kind: Marker type (LINE_LIST 5, SPHERE_LIST 7, SPHERE 2, ...).
        position_m: Pose position [m] (orientation identity).
        scale: Scale (line width in x for lines) [m].
        rgba: Colour, each in [0, 1].
        points_m: (n, 3) points [m] (lists and strips).
    """

    ns: str
    marker_id: int
    kind: int
    position_m: tuple[float, float, float]
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    points_m: np.ndarray


def marker_array(t_ns: int, frame_id: str, markers: Sequence[MarkerSpec]) -> bytes:
    """visualization_msgs/msg/MarkerArray (Jazzy's Marker: texture, uv_coordinates and
    mesh_file included), action ADD, every marker stamped ``t_ns`` in ``frame_id``: padding
    bytes zero, so the same markers are the same bytes (rclpy's serializer leaves its
    alignment gaps uninitialized)."""
    layout = _Layout()
    layout.count(len(markers))
    for marker in markers:
        _header(layout, frame_id, t_ns)
        layout.string(marker.ns)
        layout.int32s(marker.marker_id, marker.kind, 0)  # id, type, action ADD
        layout.doubles(7, sequence=False, values=np.array([*marker.position_m, 0, 0, 0, 1.0]))
        layout.doubles(3, sequence=False, values=np.array(marker.scale))
        layout.float32s(*marker.rgba)
        layout.stamp(0)  # lifetime: forever
        layout.octet(0)  # frame_locked
        layout.points(marker.points_m)
        layout.count(0)  # colors
        layout.string("")  # texture_resource
        _header(layout, "", 0)  # texture: sensor_msgs/CompressedImage
        layout.string("")  # format
        layout.count(0)  # data
        layout.count(0)  # uv_coordinates
        layout.string("")  # text
        layout.string("")  # mesh_resource
        layout.string("")  # mesh_file.filename
        layout.count(0)  # mesh_file.data
        layout.octet(0)  # mesh_use_embedded_materials
    return padded(bytes(layout.buffer))
