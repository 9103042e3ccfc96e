"""Command-line arguments of ``pkm replay`` and ``pkm regress``.

Kept apart from the implementations so that building the ``pkm`` parser imports neither
rclpy nor rosbags.
"""

from __future__ import annotations

import argparse


def add_replay_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``pkm replay`` arguments."""
    parser.add_argument("bag", help="bag directory")
    pace = parser.add_mutually_exclusive_group()
    pace.add_argument("--rate", type=float, default=1.0,
                      help="bag seconds per wall second (default 1.0)")
    pace.add_argument("--as-fast-as-possible", action="store_true",
                      help="publish without pacing")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC",
                        help="replay only these topics (/clock is always replayed)")
    parser.add_argument("--wait-subscribers", type=int, default=0, metavar="N",
                        help="first wait until N subscriptions matched the replayed topics, "
                             "then keep every message for the readers (reliable, KEEP_ALL, "
                             "at most 5 messages per topic ahead of their acknowledgements)")
    parser.add_argument("--ack-timeout", type=float, default=10.0, metavar="S",
                        help="fail (exit 2) when a reader has not acknowledged a message "
                             "within S seconds (default 10)")


def add_regress_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``pkm regress`` arguments."""
    parser.add_argument("bag", help="bag directory")
    parser.add_argument("--controller", required=True, metavar="NODE_OR_SCHEME",
                        help="a scheme (run here with the bag's experiment), 'external' or a "
                             "node name (a controller already running in the ROS graph)")
    parser.add_argument("--experiment", help="use this experiment's gains instead of the "
                                             "bag's (same robot; the bag's rate and duration)")
    parser.add_argument("--timeout", type=float, default=10.0,
                        help="seconds to wait for each command (default 10)")
