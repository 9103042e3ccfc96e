"""Machining metric set of seed 002 (eq 55-58 and the redundancy figures) on synthetic records."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metric_sets import machining
from pkm_ros.core.record import RunRecord
from pkm_ros.core.robots import load_robot

ROBOT = load_robot("arrow")
N = 40
TS = 2e-4
X_REF = ROBOT.home_pose + np.array([0.01, -0.02, 0.03, 0.1, 0.2])
ERROR_X = np.array([1e-6, -2e-6, 2e-6, math.radians(0.01), math.radians(-0.02)])  # truth - ref
ERROR_Q = np.array([1e-6, -1e-6, 2e-6, -2e-6, 3e-6, -3e-6, 1e-4, -2e-4])  # ref - encoder


def null_vector(X: np.ndarray) -> np.ndarray:
    """A unit vector of the null space of J_m^T (plant geometry) at pose X."""
    J = ROBOT.assembled.module_jacobian(ROBOT.assembled.check_pose(X))
    return np.linalg.svd(J.T)[2][4]


def record(null_n: float = 300.0, nominal: bool = False) -> RunRecord:
    """N samples at rest at X_REF with constant errors; slider forces = (0, 0, 150 N, 0) of
    wrench through J_m^T of the plant at the true pose (``nominal``: of the controllers' model
    at the reference) + ``null_n`` N along the true null space; turntable (10, 10) N*m; q2 at
    +2500 N on the last 4 samples."""
    truth = np.tile(X_REF + ERROR_X, (N, 1))
    q_ref = np.tile(ROBOT.ik(X_REF), (N, 1))
    effort = np.zeros((N, 8))
    kinematics, pose = (ROBOT.nominal, X_REF) if nominal else (ROBOT.assembled, truth[0])
    J = kinematics.module_jacobian(kinematics.check_pose(pose))
    lift = J @ np.linalg.solve(J.T @ J, np.array([0.0, 0.0, 150.0, 0.0]))
    effort[:, :6] = lift + null_n * null_vector(truth[0])
    effort[:, 6:] = 10.0
    effort[-4:, 1] = 2500.0
    state = np.linspace(0.0, 50.0, N)[:, None]
    return RunRecord(
        t_s=np.arange(N) * TS, encoder=q_ref - ERROR_Q, command=effort.copy(),
        reference_q=q_ref, reference_q_dot=np.zeros((N, 8)),
        reference_X=np.tile(X_REF, (N, 1)), truth_X=truth, truth_q=q_ref.copy(),
        truth_q_dot=np.zeros((N, 8)), effort=effort, loop_gap_m=np.full(N, 1e-12),
        actuator_names=ROBOT.actuator_names, task_names=ROBOT.task_names,
        controller_state=state, controller_state_names=("module_integral_null",),
        internal_force=np.tile([3.0, 4.0, 0.0] * 7, (N, 1)))


def test_eq_55_58_against_hand_values() -> None:
    """RMSET_C = |e_xyz|, RMSER_C = |e_yaw, e_roll| in deg, RMSET_J over six sliders and
    RMSER_J over the two turntable motors in deg, for constant errors."""
    m = machining.machining_metrics(ROBOT, record(), 0.0, 1.0)
    assert m["rmset_c_m"] == pytest.approx(3e-6, rel=1e-9)
    assert m["rmser_c_deg"] == pytest.approx(math.hypot(0.01, 0.02), rel=1e-9)
    assert m["rmset_j_m"] == pytest.approx(math.sqrt(2 * (1 + 4 + 9)) * 1e-6, rel=1e-9)
    assert m["rmser_j_deg"] == pytest.approx(math.degrees(math.hypot(1e-4, 2e-4)), rel=1e-9)
    assert m["n_samples"] == N


def test_encoder_cartesian_error_is_the_pseudo_inverse_of_the_joint_error() -> None:
    """The paper's Cartesian error J_m^+ q~ (numpy's pinv here) and theta_x~ = (q~T1 - q~T2)/2."""
    m = machining.machining_metrics(ROBOT, record(), 0.0, 1.0)
    J = ROBOT.inverse_jacobian(X_REF)[:6, :4]
    dX = np.linalg.pinv(J) @ ERROR_Q[:6]
    assert m["rmset_c_encoder_m"] == pytest.approx(np.linalg.norm(dX[:3]), rel=1e-9)
    expected_r = math.degrees(math.hypot(dX[3], 0.5 * (ERROR_Q[6] - ERROR_Q[7])))
    assert m["rmser_c_encoder_deg"] == pytest.approx(expected_r, rel=1e-9)


def test_null_space_force_is_found_and_range_forces_are_not() -> None:
    """Forces in the range of the plant's J_m give no antagonistic force, the same wrench
    through the nominal J_m at the reference a fraction of a newton (the assembly offsets),
    300 N along the true null space 300 N; the turntable's equal torques 20/sqrt(2) N*m."""
    window = (0.0, 0.0068)  # before q2 saturates at 0.0072 s
    quiet = machining.machining_metrics(ROBOT, record(null_n=0.0), *window)
    assert quiet["peak_antagonistic_force_n"] < 1e-10
    model = machining.machining_metrics(ROBOT, record(null_n=0.0, nominal=True), *window)
    assert 1e-3 < model["peak_antagonistic_force_n"] < 1.0
    loud = machining.machining_metrics(ROBOT, record(null_n=300.0), *window)
    assert loud["peak_antagonistic_force_n"] == pytest.approx(300.0, rel=1e-9)
    assert loud["peak_turntable_fight_n_m"] == pytest.approx(20.0 / math.sqrt(2.0), rel=1e-12)


def test_saturation_share_first_time_and_peaks() -> None:
    """q2 at its 2500 N limit on 4 of 40 samples: share 0.1, first at sample 36; the peak
    closure force is |(3, 4, 0)| = 5 N; the integral's null part peaks at 50 N."""
    m = machining.machining_metrics(ROBOT, record(), 0.0, 1.0)
    assert m["saturated_step_share_module"] == pytest.approx(0.1, abs=1e-12)
    assert m["first_saturation_s"] == pytest.approx(36 * TS, abs=1e-15)
    assert m["peak_actuator_effort"]["q2"] == 2500.0
    assert m["effort_limit"]["qT1"] == 127.0
    assert m["peak_closure_force_n"]["closure6"] == pytest.approx(5.0, rel=1e-12)
    assert m["peak_module_integral_null"] == pytest.approx(50.0, rel=1e-12)


def test_window_and_refusals() -> None:
    """A window without samples is refused (compute) or reported unavailable (compute_window);
    task names without yaw/roll are refused."""
    with pytest.raises(ConfigError, match="no sample in the window"):
        machining.machining_metrics(ROBOT, record(), 5.0, 6.0)
    experiment = SimpleNamespace(robot="arrow", metrics={"start_s": 5.0, "end_s": 6.0},
                                 duration_s=6.0)
    values, unavailable = machining.compute_window(experiment, None, record())
    assert values == {"n_samples": 0}
    assert "rmset_c_encoder_m" in unavailable
    bad = record()
    bad.task_names = ("x", "y", "z", "theta_z", "roll")
    with pytest.raises(ConfigError, match="lacks yaw"):
        machining.machining_metrics(ROBOT, bad, 0.0, 1.0)


def test_compare_lines_put_the_paper_beside() -> None:
    """compare_lines lists each run's eq 55-58 figures (Cartesian ones from the encoders, as
    the paper measured them) and the paper's Table 3 row."""
    m = machining.machining_metrics(ROBOT, record(), 0.0, 1.0)
    paper = {"rmset_c_encoder_m": 7.0574e-06, "rmser_c_encoder_deg": 0.0170,
             "rmset_j_m": 6.8796e-06, "rmser_j_deg": 0.0240}
    lines = machining.compare_lines(["a"], {"a": m}, [SimpleNamespace(paper=paper)])
    ours = f"{m['rmset_c_encoder_m']:.4e}"
    assert any(line.startswith("a ") and ours in line for line in lines)
    assert any("7.0574e-06" in line for line in lines)
