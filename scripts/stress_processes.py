"""Run the processes layout N times in a row and count the runs that did not end OK.

    .venv/bin/python scripts/stress_processes.py [--runs 50] [--experiment veloce_p2p_affpd]
        [--duration 0.01]

Each run is one OS process per node on a private ROS domain, with a bag; a failed run prints
the supervisor's message (the node, its exit code or signal, its last output lines). Exits 1
when any run failed.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from pkm_ros.core.experiment import load_experiment
from pkm_ros.tools.graph import run_processes
from pkm_ros.tools.ros_env import DomainLease


def main() -> int:
    """Parse the arguments, run, print the count."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--experiment", default="veloce_p2p_affpd")
    parser.add_argument("--duration", type=float, default=0.01, help="sim time per run [s]")
    args = parser.parse_args()
    if args.runs < 1 or not args.duration > 0.0:
        parser.error("--runs must be >= 1 and --duration > 0")
    experiment = load_experiment(args.experiment).with_overrides(duration_s=args.duration)
    failed = 0
    with DomainLease():
        for run in range(args.runs):
            with tempfile.TemporaryDirectory() as directory:
                result = run_processes(experiment, Path(directory) / "bag")
            if not (result.ok and result.steps == experiment.n_steps):
                failed += 1
                print(f"run {run + 1}: {result.message}", flush=True)
    print(f"{args.runs - failed} of {args.runs} runs of {args.experiment} in the processes "
          f"layout ended OK")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
