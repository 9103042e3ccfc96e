"""Plant cost per control step [us] of every bench entry, in the pure-core loop.

    .venv/bin/python scripts/bench_plant.py [--repeat 3] [--duration 0.3]

Runs each entry of config/bench.yaml at its rates through `pkm_ros.tools.bench`'s core measurement
(median of plant.step over up to 2000 steps of the experiment, its controller in the loop) and
prints the median over ``--repeat`` runs. To compare two versions, run it from both trees in
turn (e.g. an older commit checked out with ``git worktree add`` and put first on PYTHONPATH).
"""

from __future__ import annotations

import argparse
import statistics

from pkm_ros.core.config import config_dir, load_yaml
from pkm_ros.core.experiment import load_experiment
from pkm_ros.tools.bench import _core


def main() -> None:
    """Print one line per entry and rate: plant and controller us per step."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=0.3, help="sim time per run [s]")
    args = parser.parse_args()
    for entry, spec in load_yaml(config_dir() / "bench.yaml").items():
        base = load_experiment(spec["experiment"])
        for rate in spec["rates_hz"]:
            experiment = base.with_overrides(rate_hz=float(rate), duration_s=args.duration)
            runs = [_core(experiment) for _ in range(args.repeat)]
            plant = statistics.median(r["plant_step_us"] for r in runs)
            controller = statistics.median(r["controller_update_us"] for r in runs)
            print(f"{entry:<24}{rate:>8.0f} Hz  plant {plant:6.1f} us/step  "
                  f"controller {controller:6.1f} us/update", flush=True)


if __name__ == "__main__":
    main()
