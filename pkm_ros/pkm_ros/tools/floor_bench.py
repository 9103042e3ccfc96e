"""The floor of a lockstep step over ROS: an empty round trip, raw bytes both ways.

A "plant" publishes a 2-joint JointState as serialized bytes; an "echo controller" answers
each with the same bytes on a second topic; the plant publishes the next state when the answer
comes. No physics, no control law, no Python message objects (raw subscriptions, bytes
published): what is left is rclpy, the executor and DDS, with our loop QoS and the
EventsExecutor our nodes spin. ``composed``: both nodes on one executor in this process;
``processes``: the echo in a child process (``python -m pkm_ros.tools.floor_bench echo``).

`pkm bench` sets each layout's per-step time beside this floor: what the graph spends beyond
its plant, its controller and this round trip is our glue.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np

from pkm_interfaces_py import cdr, convert, qos

STATE_TOPIC = "/pkm_floor/state"
ANSWER_TOPIC = "/pkm_floor/answer"
READY_TIMEOUT_S = 30.0
WARM_UP_ROUND_TRIPS = 200
ANSWER_TIMEOUT_S = 10.0


def _state_bytes() -> bytes:
    """One serialized 2-joint encoder state (position and velocity), as the plant sends."""
    writer = cdr.JointStateCdr(("d1", "d3"), 2, 2, 0)
    return writer.serialize(0, np.zeros(2), np.zeros(2), None)


def _echo_node(context, name: str):
    """A node answering every state with its bytes (the controller's part of a step)."""
    from rclpy.node import Node

    node = Node(name, context=context)
    publisher = node.create_publisher(convert.JointState, ANSWER_TOPIC, qos.LOOP)
    node.create_subscription(convert.JointState, STATE_TOPIC, publisher.publish, qos.LOOP,
                             raw=True)
    return node


def _plant_loop(spin_once: Callable[[float], None], publisher, answers: list[int],
                round_trips: int, ready: Callable[[], bool]) -> float:
    """Send a state, wait for its answer, ``round_trips`` times after a warm-up; the mean
    round trip [us]."""
    deadline = time.monotonic() + READY_TIMEOUT_S
    while not ready():
        if time.monotonic() > deadline:
            raise RuntimeError("the echo controller never matched the floor topics")
        spin_once(0.01)
    data = _state_bytes()
    start = 0.0
    for k in range(WARM_UP_ROUND_TRIPS + round_trips):
        if k == WARM_UP_ROUND_TRIPS:
            start = time.perf_counter()
        target = answers[0] + 1
        publisher.publish(data)
        while answers[0] < target:
            spin_once(0.1)
            if time.monotonic() > deadline + ANSWER_TIMEOUT_S:
                raise RuntimeError("the echo controller stopped answering")
        deadline = time.monotonic()
    return (time.perf_counter() - start) / round_trips * 1e6


def round_trip_floor_us(layout: str, round_trips: int = 2000) -> float:
    """The mean empty lockstep round trip [us] in ``layout`` (``composed`` or ``processes``),
    on this process's ROS_DOMAIN_ID.

    Raises:
        ValueError: An unknown layout or round_trips < 1.
        RuntimeError: The echo never matched or stopped answering.
    """
    if layout not in ("composed", "processes"):
        raise ValueError(f"layout: expected composed or processes, got {layout!r}")
    if round_trips < 1:
        raise ValueError(f"round_trips must be >= 1, got {round_trips}")
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node

    from pkm_ros.nodes.common import ros_context

    with ros_context() as context:
        plant = Node("floor_plant", context=context)
        answers = [0]

        def on_answer(_: bytes) -> None:
            answers[0] += 1

        publisher = plant.create_publisher(convert.JointState, STATE_TOPIC, qos.LOOP)
        plant.create_subscription(convert.JointState, ANSWER_TOPIC, on_answer, qos.LOOP,
                                  raw=True)
        executor = EventsExecutor(context=context)
        executor.add_node(plant)
        echo = child = None
        if layout == "composed":
            echo = _echo_node(context, "floor_echo")
            executor.add_node(echo)
        else:
            child = subprocess.Popen([sys.executable, "-m", "pkm_ros.tools.floor_bench", "echo"],
                                     env=os.environ.copy())

        def ready() -> bool:
            return publisher.get_subscription_count() >= 1 and \
                plant.count_publishers(ANSWER_TOPIC) >= 1

        try:
            return _plant_loop(lambda t: executor.spin_once(timeout_sec=t), publisher,
                               answers, round_trips, ready)
        finally:
            if child is not None:
                child.terminate()
                child.wait(timeout=10)
            executor.shutdown()
            for node in (echo, plant):
                if node is not None:
                    node.destroy_node()


def _echo_main() -> int:
    """The child of the processes floor: echo until terminated."""
    import signal

    from rclpy.experimental import EventsExecutor

    from pkm_ros.nodes.common import ros_context

    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    with ros_context() as context:
        node = _echo_node(context, "floor_echo")
        executor = EventsExecutor(context=context)
        executor.add_node(node)
        try:
            while context.ok():
                executor.spin_once(timeout_sec=0.1)
        finally:
            executor.shutdown()
            node.destroy_node()
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m pkm_ros.tools.floor_bench [composed|processes|echo] [--round-trips N]``."""
    parser = argparse.ArgumentParser(prog="floor_bench", description=__doc__.splitlines()[0])
    parser.add_argument("layout", choices=("composed", "processes", "echo"))
    parser.add_argument("--round-trips", type=int, default=2000)
    args = parser.parse_args(argv)
    if args.layout == "echo":
        return _echo_main()
    print(f"{args.layout}: {round_trip_floor_us(args.layout, args.round_trips):.1f} us per "
          "empty lockstep round trip")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
