"""Cartesian RMSE metrics of seed 004 eq 12-13 against hand calculations."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metric_sets import rmse
from pkm_ros.core.metrics import experiment_metrics
from pkm_ros.core.record import RunRecord


def record(truth: np.ndarray, reference: np.ndarray, effort: np.ndarray | None = None,
           gaps: np.ndarray | None = None) -> RunRecord:
    """A 4-DOF (x, y, z, theta_z) record of len(truth) samples at 10 kHz."""
    n = len(truth)
    zeros = np.zeros((n, 4))
    return RunRecord(
        t_s=np.arange(n) * 1e-4, encoder=zeros, command=zeros, reference_q=zeros,
        reference_q_dot=zeros, reference_X=np.asarray(reference, float),
        truth_X=np.asarray(truth, float), truth_q=zeros, truth_q_dot=zeros,
        effort=zeros if effort is None else np.asarray(effort, float),
        loop_gap_m=np.zeros(n) if gaps is None else np.asarray(gaps, float),
        actuator_names=("q1", "q2", "q3", "q4"), task_names=("x", "y", "z", "theta_z"))


def test_rmse_matches_eq_12_and_13_by_hand() -> None:
    """Errors (3, 4, 0) mm, 0.01 rad then zero: RMSET = 5/sqrt(2) mm, RMSER = 0.01/sqrt(2) rad."""
    reference = np.array([[0.1, 0.0, -0.7, 0.2], [0.0, 0.1, -0.6, 0.0]])
    truth = reference + np.array([[0.003, 0.004, 0.0, 0.01], [0.0, 0.0, 0.0, 0.0]])
    metrics = rmse.rmse_metrics(record(truth, reference), 0.0, 1.0)
    assert_allclose(metrics["rmse_t_cm"], 0.5 / math.sqrt(2.0), rtol=1e-12)
    assert_allclose(metrics["rmse_r_deg"], math.degrees(0.01 / math.sqrt(2.0)), rtol=1e-12)
    assert_allclose(metrics["max_error_t_mm"], 5.0, rtol=1e-12)
    assert_allclose(metrics["max_error_r_deg"], math.degrees(0.01), rtol=1e-12)
    assert_allclose([metrics["rmse_axis_mm"][a] for a in "xyz"],
                    [3.0 / math.sqrt(2.0), 4.0 / math.sqrt(2.0), 0.0], rtol=1e-12, atol=1e-15)
    assert metrics["n_samples"] == 2


def test_window_limits_the_samples() -> None:
    """Only samples with start <= t <= end enter the mean."""
    reference = np.zeros((3, 4))
    truth = np.array([[0.01, 0, 0, 0], [0.02, 0, 0, 0], [0.04, 0, 0, 0]])
    metrics = rmse.rmse_metrics(record(truth, reference), 1e-4, 2e-4)
    assert_allclose(metrics["rmse_t_cm"], 100.0 * math.sqrt((0.02 ** 2 + 0.04 ** 2) / 2.0),
                    rtol=1e-12)
    assert metrics["n_samples"] == 2


def test_peak_torque_and_gap_are_reported() -> None:
    """Peak |effort| per actuator and the largest finite loop-closure gap."""
    effort = np.array([[1.0, -2.0, 0.5, 0.0], [-3.0, 1.0, 0.0, 127.0]])
    metrics = rmse.rmse_metrics(record(np.zeros((2, 4)), np.zeros((2, 4)), effort,
                                       np.array([1e-10, np.nan])), 0.0, 1.0)
    assert metrics["peak_torque_n_m"] == {"q1": 3.0, "q2": 2.0, "q3": 0.5, "q4": 127.0}
    assert metrics["max_loop_closure_gap_m"] == 1e-10


def test_empty_window_is_refused() -> None:
    """A window past the record raises ConfigError."""
    with pytest.raises(ConfigError, match="no sample in the window"):
        rmse.rmse_metrics(record(np.zeros((2, 4)), np.zeros((2, 4))), 1.0, 2.0)


def test_experiment_dispatch_uses_the_trajectory_window() -> None:
    """metrics.kind = rmse dispatches here and averages over [0, trajectory duration]."""
    reference = np.zeros((4, 4))
    truth = np.array([[0.0, 0.001, 0, 0], [0.0, 0.001, 0, 0], [0.0, 0.001, 0, 0],
                      [1.0, 0.0, 0, 0]])
    experiment = SimpleNamespace(name="e", metrics={"kind": "rmse"})
    trajectory = SimpleNamespace(duration_s=2e-4)
    metrics = experiment_metrics(experiment, trajectory, record(truth, reference))
    assert_allclose(metrics["rmse_t_cm"], 0.1, rtol=1e-12)


def test_window_metrics_cover_the_recorded_part_of_the_window() -> None:
    """A record ending inside the window gives `rmse_metrics` over its samples, nothing missing."""
    reference = np.zeros((3, 4))
    truth = np.array([[0.01, 0, 0, 0], [0.02, 0, 0, 0], [0.04, 0, 0, 0]])
    values, unavailable = rmse.rmse_window_metrics(record(truth, reference), 0.0, 6.0)
    assert unavailable == {}
    assert values == rmse.rmse_metrics(record(truth, reference), 0.0, 6.0)
    assert values["n_samples"] == 3


def test_a_record_before_the_window_gives_no_rmse_and_says_why() -> None:
    """No sample in the window: n_samples = 0 and every other metric missing with the window."""
    values, unavailable = rmse.rmse_window_metrics(record(np.zeros((2, 4)), np.zeros((2, 4))),
                                                   1.0, 2.0)
    assert values == {"n_samples": 0}
    assert set(unavailable) == {"rmse_t_cm", "max_error_t_mm", "rmse_r_deg", "max_error_r_deg",
                                "rmse_axis_mm", "peak_torque_n_m", "max_loop_closure_gap_m"}
    assert "needs samples in t = 1-2 s; the record covers 0-0.0001 s" in unavailable["rmse_t_cm"]


def test_needed_window_is_the_trajectory_window() -> None:
    """Without start_s / end_s the window is [0, trajectory duration]; both override it."""
    trajectory = SimpleNamespace(duration_s=6.0)
    assert rmse.needed_window_s(SimpleNamespace(duration_s=0.01, metrics={}), trajectory) == \
        (0.0, 6.0)
    chosen = SimpleNamespace(duration_s=0.01, metrics={"start_s": 1.0, "end_s": 2.0})
    assert rmse.needed_window_s(chosen, trajectory) == (1.0, 2.0)


def test_compare_columns_keep_a_blank_before_negative_and_wide_figures() -> None:
    """A -198916 % improvement prints as its own blank-separated column (no "--198916.1"
    run-in, a wider figure in 3 significant digits), and scientific cells keep their width."""
    from pkm_ros.core.metric_sets.rmse import _cell

    row = _cell(None, 9, "f") + _cell(-198916.1, 9, "f") + _cell(-12.5, 9, "f")
    assert row == "        -" + " -1.99e+05" + "    -12.5"
    assert [len(_cell(v, 12, "e")) for v in (None, 2.85e-5, -3.1e12)] == [12, 12, 12]
