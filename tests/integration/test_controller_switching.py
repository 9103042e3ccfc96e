"""A controller switched at a stamp over real topics: both layouts give the core loop's run
bit for bit, the bag records the stage in force, and regress reproduces the switched run."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
from numpy.testing import assert_array_equal

from pkm_ros.bags.reader import read_record
from pkm_ros.core.controllers.switching import STAGE_SIGNAL
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.simulate import simulate
from pkm_ros.tools.graph import run_composed, run_processes
from pkm_ros.tools.regress import regress

SWITCH_STEP = 50  # at_s 5 ms at 10 kHz


def early_switch(tmp_path: Path) -> Path:
    """veloce_p2p_pd_to_affpd switching at 5 ms, bumpless, in a 12 ms run."""
    path = tmp_path / "early_switch.yaml"
    path.write_text(yaml.safe_dump({
        "extends": "veloce_p2p_pd_to_affpd", "duration_s": 0.012,
        "controller": {"switches": [{"at_s": SWITCH_STEP * 1e-4, "scheme": "affpd",
                                     "gains": "veloce_affpd", "bumpless": True,
                                     "bumpless_tau_s": 0.001}]}}))
    return path


def test_a_switched_run_is_the_core_loops_in_both_layouts_and_regresses(
        ros_domain: int, tmp_path: Path) -> None:
    """PD to AFFPD at step 50: encoder states, commands and the controller state (the stage
    signal first) equal the core loop's in the composed and processes layouts, the stage
    signal flips on step 50 in the bag, and regress of the bag reproduces every command."""
    experiment = load_experiment(early_switch(tmp_path))
    core = simulate(experiment)
    stage = core.controller_state_names.index(STAGE_SIGNAL)
    for layout, runner in (("composed", run_composed), ("processes", run_processes)):
        result = runner(experiment, tmp_path / layout)
        assert result.ok and result.steps == 120, (layout, result.message)
        recorded = read_record(tmp_path / layout, core.task_names, "effort")
        assert_array_equal(recorded.encoder, core.encoder)
        assert_array_equal(recorded.command[:-1], core.command[:-1])
        assert recorded.controller_state_names == core.controller_state_names
        assert_array_equal(recorded.controller_state[:-1], core.controller_state[:-1])
        flips = np.flatnonzero(np.diff(recorded.controller_state[:-1, stage]))
        assert flips.tolist() == [SWITCH_STEP - 1], layout
    result = regress(tmp_path / "composed", "pd")
    assert result.comparison.compared == result.comparison.identical == 120


def test_bumpless_keeps_the_switch_step_on_the_outgoing_command(tmp_path: Path) -> None:
    """The same run with a hard switch jumps at step 50 to AFFPD's command; bumpless, step 50
    is what PD alone commands there (the core loop of veloce_p2p_pd up to that step)."""
    bumpless = simulate(load_experiment(early_switch(tmp_path)))
    hard_path = tmp_path / "hard.yaml"
    data = yaml.safe_load(early_switch(tmp_path).read_text())
    data["controller"]["switches"][0]["bumpless"] = False
    hard_path.write_text(yaml.safe_dump(data))
    hard = simulate(load_experiment(hard_path))
    pd_alone = simulate(load_experiment("veloce_p2p_pd").with_overrides(duration_s=0.012))
    k = SWITCH_STEP
    assert_array_equal(bumpless.command[:k + 1], pd_alone.command[:k + 1])
    assert_array_equal(hard.command[:k], pd_alone.command[:k])
    jump_hard = np.abs(hard.command[k] - hard.command[k - 1]).max()
    jump_bumpless = np.abs(bumpless.command[k] - bumpless.command[k - 1]).max()
    assert jump_bumpless < 0.1 * jump_hard, (jump_bumpless, jump_hard)
