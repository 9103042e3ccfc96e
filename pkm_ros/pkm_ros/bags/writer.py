"""What every storage's streaming writer does: topics, stamped writers, flush and close."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from pkm_interfaces_py.cdr import stamp_ns
from pkm_ros.bags.mcap_format import NEVER
from pkm_ros.bags.metadata import COMPRESSIONS, BagWriteError, Topic, bag_metadata


class BagWriter:
    """Common part of the storages: topics, custom data, counts, metadata.yaml.

    Use :func:`open_bag`. Hot path: :meth:`write_stamped` / :meth:`write`.
    """

    storage = ""

    def __init__(self, path: Path, compression: str, custom_data: dict[str, str]) -> None:
        if compression not in COMPRESSIONS:
            raise BagWriteError(f"compression: expected one of {COMPRESSIONS}, got {compression!r}")
        self.path = Path(path)
        if self.path.exists():
            raise BagWriteError(f"bag path {self.path} already exists")
        try:
            self.path.mkdir(parents=True)
        except OSError as error:
            raise BagWriteError(f"cannot create bag directory {self.path}: {error.strerror}") \
                from None
        self.compression = compression
        self.custom_data = {str(k): str(v) for k, v in custom_data.items()}
        self.topics: list[Topic] = []
        self._counts = [0]  # index = topic id; slot 0 unused
        self._stamps = [0]  # distinct stamps per topic written `once_per_stamp`
        self._last_ns = [0]  # latest stamp per topic written `once_per_stamp` [ns]
        self.start_ns = NEVER
        self.end_ns = 0
        self.closed = False
        self._typestore: Any = None

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return sum(self._counts)

    def add_topic(self, name: str, msgtype: str, offered_qos: Sequence[Any] = ()) -> int:
        """Register a topic (before its first message); return its id for :meth:`write`."""
        if any(t.name == name for t in self.topics):
            raise BagWriteError(f"topic {name} added twice")
        if self._typestore is None:
            from rosbags.typesys import Stores, get_typestore

            self._typestore = get_typestore(Stores.ROS2_JAZZY)
        try:
            msgdef, _ = self._typestore.generate_msgdef(msgtype, ros_version=2)
            rihs01 = self._typestore.hash_rihs01(msgtype)
        except Exception as error:  # rosbags raises its own types for unknown message types
            raise BagWriteError(f"topic {name}: unknown message type {msgtype!r} ({error})") \
                from None
        topic = Topic(len(self.topics) + 1, name, msgtype, msgdef, rihs01, list(offered_qos))
        self.topics.append(topic)
        self._counts.append(0)
        self._stamps.append(0)
        self._last_ns.append(0)
        self._register(topic)
        return topic.id

    def write_stamped(self, topic_id: int, data: bytes) -> None:
        """Write a loop message with its header stamp as bag time."""
        self.write(topic_id, stamp_ns(data), data)

    def stamped_writer(self, topic_id: int, once_per_stamp: bool = False,
                       stamp_offset: int = 4) -> Callable[[bytes], None]:
        """The recorder's callback for one topic: `write_stamped` bound to it.

        Args:
            topic_id: From :meth:`add_topic`.
            once_per_stamp: Skip a message identical to one already written at its stamp (a
                state the plant re-sent, and the answers to it: a bag then does not depend on
                wall-clock timing), and count the topic's distinct stamps
                (:meth:`distinct_stamps`).
            stamp_offset: Where the stamp is in the CDR (`channels.Channel.stamp_offset`).
        """
        write = self.write
        if not once_per_stamp:
            return lambda data: write(topic_id, stamp_ns(data, stamp_offset), data)
        stamps, latest = self._stamps, self._last_ns
        seen: list[bytes] = []
        last_ns = -1

        def write_once(data: bytes) -> None:
            nonlocal last_ns
            t_ns = stamp_ns(data, stamp_offset)
            if t_ns != last_ns:
                last_ns = latest[topic_id] = t_ns
                seen.clear()
                stamps[topic_id] += 1
            elif data in seen:
                return
            seen.append(data)
            write(topic_id, t_ns, data)

        return write_once

    def step_writer(self, topic_id: int, clock_topic_id: int,
                    period_ns: int) -> Callable[[bytes], None]:
        """The recorder's callback for a topic whose messages carry no stamp and answer the
        loop's states one for one (Float64MultiArray commands): each is written at the latest
        stamp of ``clock_topic_id`` (the encoder state, written ``once_per_stamp``), or one
        period after the topic's previous message when that is later (the answer to state k
        can reach a recorder over DDS before state k itself). Counts distinct stamps.
        """
        write, stamps, latest = self.write, self._stamps, self._last_ns
        previous_ns = -period_ns

        def write_at_step(data: bytes) -> None:
            nonlocal previous_ns
            t_ns = max(latest[clock_topic_id], previous_ns + period_ns)
            previous_ns = t_ns
            stamps[topic_id] += 1
            write(topic_id, t_ns, data)

        return write_at_step

    def distinct_stamps(self, topic_id: int) -> int:
        """Distinct stamps written so far on a topic written ``once_per_stamp``."""
        return self._stamps[topic_id]

    def write(self, topic_id: int, t_ns: int, data: bytes) -> None:
        """Write one serialized message at bag time ``t_ns``."""
        raise NotImplementedError

    def flush(self) -> None:
        """Make everything written so far survive a killed process."""
        raise NotImplementedError

    def close(self) -> None:
        """Finish the storage file and write metadata.yaml (idempotent)."""
        raise NotImplementedError

    def _register(self, topic: Topic) -> None:
        raise NotImplementedError

    def _info(self, files: list[str]) -> dict[str, Any]:
        for topic in self.topics:
            topic.count = self._counts[topic.id]
        return bag_metadata(self.storage, files, self.topics, self.start_ns, self.end_ns,
                            self.compression, self.custom_data)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
