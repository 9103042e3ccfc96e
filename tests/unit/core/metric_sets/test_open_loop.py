"""Open-loop identification metrics and figure on synthetic records."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.metric_sets import open_loop
from pkm_ros.core.metrics import window_metrics
from pkm_ros.core.record import RunRecord

TS = 5e-4
DURATION_S = 0.05
ACCELERATION = np.array([1.25, -0.625])  # [m/s^2 or rad/s^2] per actuator
EFFORT = np.array([1.0, -0.5])
EXPERIMENT = SimpleNamespace(name="ol", duration_s=DURATION_S, rate_hz=2000.0,
                             metrics={"kind": "open_loop"})


UNITS = {"force": ("m", "N"), "torque": ("rad", "N*m"), "voltage": ("rad", "V"),
         "current": ("rad", "A")}


def trajectory(kind: str) -> SimpleNamespace:
    """A stand-in trajectory on a 2-actuator robot of linear (force), rotary (torque) or
    voltage-driven actuators."""
    actuator, command = UNITS[kind]
    robot = SimpleNamespace(actuator_units=(actuator,) * 2, command_units=(command,) * 2)
    return SimpleNamespace(robot=robot, duration_s=0.0)


def record(task_names: tuple[str, ...] = ("x", "y")) -> RunRecord:
    """50 ms from rest at constant acceleration: q = q0 + a t^2 / 2, q_dot = a t, the effort
    applied from row 1 on (row 0 is the start), the task moving at a constant rate."""
    t = np.arange(101) * TS
    q = np.array([0.0795, 0.1395]) + 0.5 * np.outer(t ** 2, ACCELERATION)
    X = np.array([0.1095, 0.0732]) + np.outer(t, [2e-3, 4e-4])
    effort = np.tile(EFFORT, (101, 1))
    effort[0] = 0.0
    command = np.tile(EFFORT, (101, 1))
    command[-1] = np.nan
    return RunRecord(
        t_s=t, encoder=q, command=command, reference_q=np.tile(q[0], (101, 1)),
        reference_q_dot=np.zeros((101, 2)), reference_X=np.tile(X[0], (101, 1)), truth_X=X,
        truth_q=q, truth_q_dot=np.outer(t, ACCELERATION), effort=effort,
        loop_gap_m=np.full(101, 1e-12), actuator_names=("d1", "d3"), task_names=task_names)


def test_linear_actuators_report_um_m_s_and_newtons() -> None:
    """A force-driven robot: final displacement a T^2 / 2 in um, peak velocity a T in m/s,
    peak applied force in N, and the platform's final displacement in um."""
    values = open_loop.compute(EXPERIMENT, trajectory("force"), record())
    assert list(values) == ["final_displacement_um", "task_final_displacement_um",
                            "peak_velocity_m_s", "peak_effort_n"]
    assert_allclose(list(values["final_displacement_um"].values()),
                    1e6 * 0.5 * ACCELERATION * DURATION_S ** 2, rtol=1e-12)
    assert_allclose(list(values["task_final_displacement_um"].values()),
                    [1e6 * 2e-3 * DURATION_S, 1e6 * 4e-4 * DURATION_S], rtol=1e-9)
    assert_allclose(list(values["peak_velocity_m_s"].values()),
                    np.abs(ACCELERATION) * DURATION_S, rtol=1e-12)
    assert values["peak_effort_n"] == {"d1": 1.0, "d3": 0.5}


def test_rotary_actuators_and_rotation_axes_report_mrad() -> None:
    """A torque-driven robot: mrad, rad/s and N m per actuator; a theta_z axis in mrad
    beside the translations in um."""
    values = open_loop.compute(EXPERIMENT, trajectory("torque"), record(("x", "theta_z")))
    assert set(values) == {"final_displacement_mrad", "task_final_displacement_um",
                           "task_final_displacement_mrad", "peak_velocity_rad_s",
                           "peak_effort_n_m"}
    assert_allclose(values["final_displacement_mrad"]["d1"], 1e3 * 0.5 * 1.25 * 0.05 ** 2,
                    rtol=1e-12)
    assert_allclose(values["task_final_displacement_mrad"]["theta_z"], 1e3 * 4e-4 * 0.05,
                    rtol=1e-9)
    assert list(values["task_final_displacement_um"]) == ["x"]


def test_a_complete_record_is_not_partial() -> None:
    """Through the metric-set dispatch: every metric of `compute`, nothing unavailable,
    window 0-50 ms."""
    result = window_metrics(EXPERIMENT, trajectory("force"), record())
    assert not result.partial and result.unavailable == {}
    expected = open_loop.compute(EXPERIMENT, trajectory("force"), record())
    assert {key: result.values[key] for key in expected} == expected
    assert result.needed_s == (0.0, DURATION_S)


def test_a_truncated_record_keeps_the_peaks_only() -> None:
    """Ending at 20 ms of 50 ms: the final displacements are missing with the reason, the
    peaks are those of the recorded samples."""
    values, unavailable = open_loop.compute_window(EXPERIMENT, trajectory("force"),
                                                   record().truncated(41))
    assert set(unavailable) == {"final_displacement_um", "task_final_displacement_um"}
    assert "end of the run (0.05 s); it ends at 0.02 s" in unavailable["final_displacement_um"]
    assert_allclose(values["peak_velocity_m_s"]["d1"], 1.25 * 0.02, rtol=1e-12)
    assert values["peak_effort_n"] == {"d1": 1.0, "d3": 0.5}


def test_unknown_command_kind_is_refused() -> None:
    """A robot whose actuator and command units have no scale here is a ConfigError naming
    them."""
    with pytest.raises(ConfigError,
                       match=r"no open_loop units for actuators in \[\('rad', 'A'\)\]"):
        open_loop.compute(EXPERIMENT, trajectory("current"), record())


def test_plot_writes_a_png(tmp_path: Path) -> None:
    """The figure (displacements, velocities, command) is written as a PNG file."""
    path = tmp_path / "figures" / "ol.png"
    open_loop.plot(EXPERIMENT, trajectory("force"), record(), path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
