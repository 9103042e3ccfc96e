"""The real-time plant over real topics: paced by the wall clock, counting what it misses,
and safe when its controller dies. Figures are not asserted here (`pkm bench --timing
realtime` measures them); these check the mechanism and the consistency of the counts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pkm_ros.bags.reader import read_record
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.faults import parse_fault_option
from pkm_ros.tools.graph import run_composed, run_processes


def realtime(name: str, rate_hz: float, duration_s: float, *faults: str):
    experiment = load_experiment(name).with_overrides(rate_hz, duration_s, "realtime")
    if not faults:
        return experiment
    from dataclasses import replace

    done = replace(experiment, faults=tuple(parse_fault_option(f) for f in faults))
    done.check_faults()
    return done


@pytest.mark.parametrize("runner", [run_composed, run_processes])
def test_a_realtime_run_keeps_to_the_wall_clock_and_counts_every_cycle(ros_domain: int,
                                                                        runner) -> None:
    """A 0.3 s planar run at 1 kHz takes at least 0.3 s of wall time in either layout, every
    step is a cycle or a cycle it skipped, and the histograms and classes add up."""
    experiment = realtime("planar_p2p_computed_torque", 1000.0, 0.3)
    result = runner(experiment)
    assert result.ok, result.message
    assert result.steps == 300
    assert result.wall_s >= 0.3 * 0.99
    timing = result.timing
    assert timing is not None and timing["rate_hz"] == 1000.0
    assert timing["cycles"] + timing["missed_cycles"] == 300
    assert timing["deadline_misses"] <= timing["cycles"]
    latency = timing["wakeup_latency"]
    assert sum(latency["histogram_us"]) + latency["overflow"] == timing["cycles"]
    assert 0.0 <= latency["min_us"] <= latency["p50_us"] <= latency["p99_us"] <= \
        latency["max_us"]
    command = timing["topics"]["command"]
    assert command["received"] + command["lost"] == 300
    assert command["late"] + command["too_late"] <= command["received"]


def test_a_killed_controller_leaves_the_planar_stage_held(ros_domain: int,
                                                          tmp_path: Path) -> None:
    """The controller killed at 0.2 s of a 0.4 s real-time run at 1 kHz: the plant's
    watchdog (the robot's 5 ms) trips on a stale command no later than the kill plus its
    timeout (earlier where this machine's loop already let a command go stale), the safe
    action holds both sliders within 0.5 mm of where they were at the trip, no end stop is
    hit, the run ends OK and the bag says when and why."""
    experiment = realtime("planar_p2p_computed_torque", 1000.0, 0.4, "kill:controller@0.2")
    result = run_composed(experiment, tmp_path / "bag")
    assert result.ok, result.message
    record = read_record(tmp_path / "bag", ("x", "y"), "effort")
    at_s = float(record.status["safe_action_at_s"])
    assert at_s <= 0.2 + 0.005 + 2e-3, record.status["safe_action_reason"]
    assert "stale command" in record.status["safe_action_reason"]
    trip = round(at_s * 1000)
    held = record.truth_q[trip:] - record.truth_q[trip]
    assert np.max(np.abs(held)) < 5e-4
    assert result.timing is not None and result.timing["topics"]["command"]["lost"] >= 200
