"""Seed 003 metric sets on synthetic records with known answers: Test 1 and contact."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metric_sets import contact, sphere_circle
from pkm_ros.core.record import RunRecord
from pkm_ros.core.robots import load_robot

ROBOT = load_robot("h4")
TASK = ("x", "y", "z", "pitch", "alpha")
NAMES = ("q1", "q2", "q3", "q4", "table")
P_K = np.array([6.4, 8.0, 15.42])  # N/mm


def record(truth: np.ndarray, reference: np.ndarray, force: np.ndarray) -> RunRecord:
    """A 1 kHz record with the given task poses and contact force (channel contact0)."""
    n = truth.shape[0]
    zeros = np.zeros((n, 5))
    wrench = np.column_stack([force, np.zeros((n, 3))])
    return RunRecord(
        t_s=np.arange(n) * 1e-3, encoder=zeros, command=zeros, reference_q=zeros,
        reference_q_dot=zeros, reference_X=reference, truth_X=truth, truth_q=zeros,
        truth_q_dot=zeros, effort=np.tile([1.0, -2.0, 0.5, 0.25, 0.1], (n, 1)),
        loop_gap_m=np.full(n, 1e-12), actuator_names=NAMES, task_names=TASK,
        environment_wrench=wrench,
        environment_wrench_names=tuple(f"contact0_{a}" for a in
                                       ("fx", "fy", "fz", "mx", "my", "mz")))


def scenario() -> tuple[RunRecord, SimpleNamespace, SimpleNamespace]:
    """3 s at alpha = 0.1 rad: free for 1 s, then pushed off the path by Delta (ramp in and
    hold) with f = P_K Delta, a hold window from 2 to 3 s."""
    n = 3001
    t = np.arange(n) * 1e-3
    reference = np.tile([0.01, 0.0, 0.12, 0.05, 0.1], (n, 1))
    delta_mm = np.array([-2.0, 0.5, 4.0]) * np.clip(t - 1.0, 0.0, 0.5)[:, None] / 0.5
    truth = reference.copy()
    truth[:, :3] += 1e-3 * delta_mm
    truth[:, 3] += np.radians(0.02) * np.sin(t)
    force = P_K * delta_mm
    experiment = SimpleNamespace(
        name="synthetic", metrics={"contact_wrench": "contact0", "contact_threshold_n": 0.5,
                                   "steady_settle_s": 0.5},
        scheme="impedance", gains={"stiffness": [6.4, 8.0, 15.42, 37000.0]}, paper={})
    trajectory = SimpleNamespace(robot=ROBOT, duration_s=3.0, hold_window_s=(1.5, 3.0))
    return record(truth, reference, force), experiment, trajectory


def test_test1_errors_are_per_workpiece_axis() -> None:
    """A world offset (0, 1, 0) mm at alpha = 0.1 rad reads (0, cos 0.1, -sin 0.1) mm on the
    workpiece; orientation and table errors in degrees; peak torques per actuator."""
    n = 11
    reference = np.tile([0.0, 0.0, 0.12, 0.0, 0.1], (n, 1))
    truth = reference + np.array([0.0, 1e-3, 0.0, np.radians(0.05), np.radians(-0.02)])
    metrics = sphere_circle.tracking_metrics(record(truth, reference, np.zeros((n, 3))),
                                             np.zeros(3), 0.0, 1.0)
    # truth uses its own alpha (0.1 rad - 0.02 deg): the offset rotates by both angles
    alpha_t = 0.1 - np.radians(0.02)
    p_t = np.array([0.0, np.cos(alpha_t) * 1e-3 + np.sin(alpha_t) * 0.12,
                    -np.sin(alpha_t) * 1e-3 + np.cos(alpha_t) * 0.12])
    p_r = np.array([0.0, np.sin(0.1) * 0.12, np.cos(0.1) * 0.12])
    assert_allclose([metrics["max_error_w_mm"][a] for a in ("xw", "yw", "zw")],
                    1e3 * np.abs(p_t - p_r), rtol=1e-9)
    assert_allclose(metrics["max_error_orientation_deg"], 0.05, rtol=1e-9)
    assert_allclose(metrics["max_error_table_deg"], 0.02, rtol=1e-9)
    assert metrics["peak_torque_n_m"] == {"q1": 1.0, "q2": 2.0, "q3": 0.5, "q4": 0.25,
                                          "table": 0.1}


def test_contact_ratios_time_in_contact_and_steady_ratio() -> None:
    """With f = P_K Delta in world axes the steady ratio is P_K exactly; the motion ratio per
    workpiece axis is max |f_w| / max |Delta_w|; contact lasts while |f| > 0.5 N."""
    rec, experiment, trajectory = scenario()
    m = contact.compute(experiment, trajectory, rec)
    assert_allclose([m["steady_ratio_n_per_mm"][a] for a in ("x", "y", "z")], P_K, rtol=1e-12)
    assert_allclose([m["steady_deviation_mm"][a] for a in ("x", "y", "z")], [-2.0, 0.5, 4.0],
                    rtol=1e-9)
    alpha = 0.1
    rot = np.array([[1, 0, 0], [0, np.cos(alpha), np.sin(alpha)],
                    [0, -np.sin(alpha), np.cos(alpha)]])
    dev_w, f_w = rot @ [-2.0, 0.5, 4.0], rot @ (P_K * [-2.0, 0.5, 4.0])
    for i, a in enumerate(("xw", "yw", "zw")):
        assert_allclose(m["max_deviation_w_mm"][a], abs(dev_w[i]), rtol=1e-9)
        assert_allclose(m["max_force_w_n"][a], abs(f_w[i]), rtol=1e-9)
        assert_allclose(m["ratio_motion_n_per_mm"][a], abs(f_w[i]) / abs(dev_w[i]), rtol=1e-9)
    # |f| > 0.5 N from t where |P_K Delta(t)| = 0.5 N on the ramp, to the end
    full = np.linalg.norm(P_K * [-2.0, 0.5, 4.0])
    expected = 2.0 - 0.5 * 0.5 / full
    assert_allclose(m["time_in_contact_s"], expected, atol=2e-3)
    assert_allclose(m["peak_contact_force_n"], full, rtol=1e-12)
    assert m["p_k_n_per_mm"] == {"x": 6.4, "y": 8.0, "z": 15.42}


def test_a_missing_contact_channel_is_named() -> None:
    """A record without contact0_fx/fy/fz is refused naming the setting and what it has."""
    rec, experiment, trajectory = scenario()
    experiment.metrics["contact_wrench"] = "contact3"
    with pytest.raises(ConfigError, match=r"no contact3_fx/fy/fz .*contact0_fx"):
        contact.compute(experiment, trajectory, rec)


def test_settle_longer_than_the_hold_is_refused() -> None:
    """steady_settle_s must leave part of the hold."""
    rec, experiment, trajectory = scenario()
    experiment.metrics["steady_settle_s"] = 2.0
    with pytest.raises(ConfigError, match="steady_settle_s"):
        contact.compute(experiment, trajectory, rec)


def test_figures_are_written(tmp_path) -> None:
    """Both sets write their paper-style figure."""
    rec, experiment, trajectory = scenario()
    contact.plot(experiment, trajectory, rec, tmp_path / "c.png")
    sphere_circle.plot(experiment, trajectory, rec, tmp_path / "s.png")
    assert (tmp_path / "c.png").stat().st_size > 10_000
    assert (tmp_path / "s.png").stat().st_size > 10_000


def test_a_record_ending_before_the_hold_gives_all_but_the_steady_ratio() -> None:
    """A record that stops at 1.8 s (inside the ramp-and-hold, before the hold ends) gives
    the deviation, force and Test 1 figures of what it covers and names the steady ratio as
    unavailable; one with no sample of the window gives nothing, each metric with a reason."""
    rec, experiment, trajectory = scenario()
    keep = rec.t_s <= 1.8 + 1e-12
    short = RunRecord(**{**rec.__dict__, **{name: getattr(rec, name)[keep] for name in (
        "t_s", "encoder", "command", "reference_q", "reference_q_dot", "reference_X",
        "truth_X", "truth_q", "truth_q_dot", "effort", "loop_gap_m", "environment_wrench")}})
    values, unavailable = contact.compute_window(experiment, trajectory, short)
    assert set(unavailable) == {"steady_deviation_mm", "steady_force_n",
                                "steady_ratio_n_per_mm"}
    assert "needs the contact hold t = 2-3 s; the record ends at 1.8 s" in \
        unavailable["steady_force_n"]
    assert_allclose(values["max_deviation_w_mm"]["xw"], 2.0, rtol=1e-9)
    late = SimpleNamespace(**{**experiment.__dict__,
                              "metrics": {**experiment.metrics, "start_s": 2.5}})
    values, unavailable = contact.compute_window(late, trajectory, short)
    assert values == {"n_samples": 0}
    assert "max_error_w_mm" in unavailable and "peak_contact_force_n" in unavailable
    values, unavailable = sphere_circle.compute_window(late, trajectory, short)
    assert values == {"n_samples": 0} and "max_error_table_deg" in unavailable
