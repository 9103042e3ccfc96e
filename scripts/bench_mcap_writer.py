"""Cost per message of our MCAP writer against the `mcap` package's Writer, on the same
stream of 10 kHz JointState bytes, and whether each leaves chunks on disk as they fill.

    .venv/bin/python scripts/bench_mcap_writer.py [--messages 200000] [--repeat 5]

Both write uncompressed 1 MiB chunks with message indexes and a summary. "On disk while
open" is the share of written messages a reader finds in the file before `close` (the
crash-safety property our recorder relies on: a killed recorder keeps its complete chunks).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType, Writer

from pkm_interfaces_py import cdr, qos
from pkm_ros.bags import open_bag
from pkm_ros.bags.recovery import scan_mcap

PERIOD_NS = 100_000
CHUNK = 1 << 20


def stream(n: int) -> list[tuple[int, bytes]]:
    """n encoder-state messages of a 4-actuator robot at 10 kHz."""
    writer = cdr.JointStateCdr(("q1", "q2", "q3", "q4"), 4)
    position = np.zeros(4)
    out = []
    for k in range(n):
        position[0] = k
        out.append((k * PERIOD_NS, writer.serialize(k * PERIOD_NS, position)))
    return out


def ours(messages: list[tuple[int, bytes]], folder: Path) -> tuple[float, float]:
    """us per message of pkm_ros.bags, and the share of messages on disk before close."""
    bag = open_bag(folder / "ours", "mcap", "none", {}, CHUNK)
    topic = bag.add_topic("/pkm/encoder_state", "sensor_msgs/msg/JointState",
                          [qos.offered_qos_for_bag(qos.LOOP)])
    write = bag.stamped_writer(topic)
    start = time.perf_counter()
    for _, data in messages:
        write(data)
    cost = (time.perf_counter() - start) / len(messages) * 1e6
    on_disk = scan_mcap(next((folder / "ours").glob("*.mcap"))).message_count
    bag.close()
    return cost, on_disk / len(messages)


def library(messages: list[tuple[int, bytes]], folder: Path) -> tuple[float, float]:
    """us per message of mcap.writer.Writer (ros2 profile, no compression) on an unbuffered
    file, and the share of messages on disk before close."""
    path = folder / "library.mcap"
    with open(path, "wb", buffering=0) as stream_file:
        writer = Writer(stream_file, chunk_size=CHUNK, compression=CompressionType.NONE)
        writer.start(profile="ros2", library="bench")
        schema = writer.register_schema("sensor_msgs/msg/JointState", "ros2msg", b"")
        channel = writer.register_channel("/pkm/encoder_state", "cdr", schema)
        start = time.perf_counter()
        for t_ns, data in messages:
            writer.add_message(channel, t_ns, data, t_ns)
        cost = (time.perf_counter() - start) / len(messages) * 1e6
        on_disk = scan_mcap(path).message_count
        writer.finish()
    return cost, on_disk / len(messages)


def main() -> None:
    """Print the median cost per message and the on-disk share of both writers."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--messages", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    messages = stream(args.messages)
    figures: dict[str, list[tuple[float, float]]] = {"pkm_ros.bags": [], "mcap.Writer": []}
    for _ in range(args.repeat):  # interleaved, each in a fresh folder
        for name, run in (("pkm_ros.bags", ours), ("mcap.Writer", library)):
            with tempfile.TemporaryDirectory() as folder:
                figures[name].append(run(messages, Path(folder)))
    for name, runs in figures.items():
        cost = statistics.median(r[0] for r in runs)
        print(f"{name:<14} {cost:6.2f} us/message, {100 * runs[0][1]:5.1f} % of the messages "
              "on disk before close")


if __name__ == "__main__":
    main()
