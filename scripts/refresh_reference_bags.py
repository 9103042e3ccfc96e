#!/usr/bin/env python3
"""Regenerate the committed reference bags in bags/, or add one.

For every bag already in bags/ (or the experiments named: this is how a bag is added), the
experiment runs through the
composed node graph for its first ``--steps`` control steps (by default as many as the
committed bag has) at its full rate (no
decimation: a regression replays every step), recorded with zstd MCAP chunks to
bags/<experiment>/. Experiments whose graph run fails are skipped and listed (the
stewart/veloce ones may be mid-change). Each fresh bag is then regressed against its own
scheme in-process and must give bitwise identical commands, else it is deleted and the
script exits 1. bags/README.md is rewritten as the index of what is committed.

Run it after an intentional change of a controller, plant or config, and commit the result:

    python scripts/refresh_reference_bags.py            # every committed bag, same lengths
    python scripts/refresh_reference_bags.py planar_p2p_pid --steps 100   # add or refresh one

Which experiments have a bag is decided by what is committed (bags/README.md lists them):
variants that differ only in duration or encoder resolution have none, which keeps bags/
small.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BAGS = REPO / "bags"
DEFAULT_STEPS = 100


# No markers: regress needs none, and their schema alone would put the 16 bags over their
# 1.5 MB budget. No periodic flush: it closes a chunk on the wall clock, so the chunk
# boundaries (not the messages) of a recording longer than one flush period would differ from
# one refresh to the next.
NODE_OVERRIDES = {"plant": {"markers_rate_hz": 0.0},
                  "recorder": {"markers_rate_hz": 0.0, "flush_period_s": 0.0}}


def refresh(name: str, steps: int, out: Path = BAGS) -> tuple[str, str]:
    """Record and verify one reference bag in ``out``; return (status, detail)."""
    from pkm_ros.core.errors import PkmError
    from pkm_ros.core.experiment import load_experiment
    from pkm_ros.tools.graph import run_composed
    from pkm_ros.tools.regress import regress
    from pkm_ros.tools.ros_env import DomainLease

    try:
        base = load_experiment(name)
        experiment = base.with_overrides(duration_s=steps * base.period_s)
        from pkm_ros.core.simulate import build_run

        build_run(experiment)
    except PkmError as error:
        return "skipped", f"does not load: {error}"
    with tempfile.TemporaryDirectory(prefix="pkm-refbag-") as tmp:
        bag = Path(tmp) / name
        start = time.perf_counter()
        try:
            with DomainLease():
                result = run_composed(experiment, bag, compression="zstd", timeout_s=300.0,
                                      node_overrides=NODE_OVERRIDES)
        except PkmError as error:
            return "skipped", f"run failed: {error}"
        if not result.ok or result.steps != experiment.n_steps:
            return "skipped", f"run failed: {result.message} ({result.steps} steps)"
        try:
            check = regress(bag, experiment.scheme)
        except PkmError as error:
            return "failed", f"regress of the fresh bag failed: {error}"
        if not check.comparison.ok or check.unanswered:
            return "failed", f"the fresh bag does not regress: {check.comparison.summary()}"
        target = out / name
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(bag, target)
    return "ok", f"{describe(target)} (recorded in {time.perf_counter() - start:.1f} s)"


def committed_steps(bag: Path) -> int | None:
    """The control steps of the committed bag ``bag`` (None if there is none)."""
    from pkm_ros.bags.contents import bag_experiment

    if not (bag / "metadata.yaml").is_file():
        return None
    with tempfile.TemporaryDirectory(prefix="pkm-refbag-") as tmp:
        experiment, _ = bag_experiment(bag, Path(tmp))
    return experiment.n_steps


def describe(bag: Path) -> str:
    """One line about a reference bag, from the bag itself."""
    from pkm_ros.bags.contents import bag_experiment, bag_topics

    with tempfile.TemporaryDirectory(prefix="pkm-refbag-") as tmp:
        experiment, _ = bag_experiment(bag, Path(tmp))
    counts = {t.name: t.count for t in bag_topics(bag)}
    commands = sum(n for topic, n in counts.items() if topic.startswith("/pkm/command/"))
    size = sum(f.stat().st_size for f in bag.iterdir())
    return (f"{experiment.robot}, {experiment.scheme}, {experiment.rate_hz:g} Hz, "
            f"{experiment.n_steps} steps ({experiment.duration_s * 1e3:g} ms), "
            f"{commands} commands, {sum(counts.values())} messages, {size / 1024:.0f} KiB")


def write_index(skipped: list[tuple[str, str]], out: Path = BAGS) -> None:
    """README.md of ``out``: what each bag holds, and what the last refresh skipped."""
    bags = sorted(p for p in out.iterdir() if (p / "metadata.yaml").is_file())
    total = sum(f.stat().st_size for bag in bags for f in bag.iterdir())
    lines = [
        "# Reference bags",
        "",
        "Written by `scripts/refresh_reference_bags.py` (do not edit): each directory is a",
        "rosbag2 v9 bag (MCAP, zstd chunks) of the first control steps of one experiment at its",
        "full rate (no decimation), recorded through the composed node graph, with the",
        "experiment embedded in its custom data. `tests/system/test_bags.py` runs",
        "`pkm regress <bag> --controller <its scheme>` on each and requires bitwise identical",
        "commands. Refresh them after an intentional change of a controller, plant or config.",
        "",
        "| bag | content |",
        "|---|---|",
    ]
    lines += [f"| `{bag.name}` | {describe(bag)} |" for bag in bags]
    if skipped:
        lines += ["", "Not generated at the last refresh:", ""]
        lines += [f"- `{name}`: {detail}" for name, detail in skipped]
    lines += ["", f"Total: {total / 1024:.0f} KiB in {len(bags)} bags.", ""]
    (out / "README.md").write_text("\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    """Refresh the named (default: the committed) reference bags; exit 1 if one fails to
    regress."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("experiments", nargs="*",
                        help="experiment names (default: those with a bag in --out)")
    parser.add_argument("--steps", type=int, default=None,
                        help="control steps per bag (default: a committed bag keeps its own "
                             f"count, a new one gets {DEFAULT_STEPS})")
    parser.add_argument("--out", type=Path, default=BAGS,
                        help="directory of the bags (default: the repository's bags/)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    known = {p.stem for p in (REPO / "config" / "experiments").glob("*.yaml")}
    committed = sorted(p.name for p in args.out.iterdir() if p.is_dir())
    names = args.experiments or [name for name in committed if name in known]
    rows = []
    for name in names:
        steps = args.steps or committed_steps(args.out / name) or DEFAULT_STEPS
        status, detail = refresh(name, steps, args.out)
        rows.append((name, status, detail))
        print(f"{name:<32} {status:<8} {detail}", flush=True)
    if not args.experiments:
        for stale in set(committed) - known:
            shutil.rmtree(args.out / stale)
            print(f"{stale:<32} removed  (no such experiment)")
    write_index([(name, detail) for name, status, detail in rows if status != "ok"], args.out)
    return 1 if any(status == "failed" for _, status, _ in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
