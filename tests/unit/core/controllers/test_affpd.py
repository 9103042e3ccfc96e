"""Adaptive feedforward + PD of seed 004 eq 10-11 with the VELOCE regressor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.controllers import build_controller
from pkm_ros.core.controllers.base import ControllerInputError
from pkm_ros.core.controllers.zoh_low_pass import ZohLowPass
from pkm_ros.core.errors import ConfigError, GainError
from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.robots import load_robot
from pkm_ros.core.simulate import simulate
from pkm_ros.core.types import Measurement, Reference

ROBOT = load_robot("veloce")
COUNT = 2.0 * math.pi / 20480000.0  # one count of the 5000 x 4096 encoder [rad]
TS = 1e-4
K = [100.0, 100.0, 5.0e4, 0.5, 0.51, 100.0]
GAINS = {"kp": 8000.0, "kd": 100.0, "adaptation_gain": K}
FC = 20.0  # [Hz] cutoff of the adaptation filter (eq 11')
A = math.exp(-2.0 * math.pi * FC * TS)
X_D = np.array([-0.05, 0.02, -0.72, -0.3])
X_DOT_D = np.array([-0.2, 0.4, 0.3, -2.0])
X_DDOT_D = np.array([-5.0, 2.0, 6.0, -30.0])


def reference(t: float, with_task: bool = True) -> Reference:
    """Joint reference of the task path X_D + t X_DOT_D + t^2/2 X_DDOT_D."""
    X = X_D + t * X_DOT_D + 0.5 * t * t * X_DDOT_D
    X_dot = X_DOT_D + t * X_DDOT_D
    q, q_dot, q_ddot = ROBOT.joint_reference(X, X_dot, X_DDOT_D)
    if not with_task:
        return Reference(position=q, velocity=q_dot, acceleration=q_ddot)
    return Reference(position=q, velocity=q_dot, acceleration=q_ddot, task_position=X,
                     task_velocity=X_dot, task_acceleration=X_DDOT_D.copy())


def measurements() -> list[np.ndarray]:
    """Encoder angles a little off the reference at t = 0 and t = Ts."""
    q0 = reference(0.0).position - np.array([3e-4, -2e-4, 1e-4, 5e-5])
    return [q0, q0 + TS * reference(0.0).velocity + np.array([2e-6, -1e-6, 0.0, 3e-6])]


@pytest.mark.parametrize("cutoff_hz", [None, FC])
def test_two_updates_match_eq_10_and_the_euler_step_of_eq_11(cutoff_hz) -> None:
    """u_k = Y_k Phi_k + tau_FB,k (eq 10, never filtered) and Phi_k+1 = Phi_k + Ts K Y_k^T w_k,
    Y on the reference: w_k = tau_FB,k (eq 11), or with f_c set the low-pass
    w_k = a w_k-1 + (1 - a) tau_FB,k from w_-1 = 0 (eq 11')."""
    gains = GAINS if cutoff_hz is None else {**GAINS, "adaptation_filter_hz": cutoff_hz}
    controller = build_controller("affpd", ROBOT, gains, TS)
    phi = ROBOT.paper_parameters.vector()
    w = np.zeros(4)
    previous_error = None
    for k, q in enumerate(measurements()):
        ref = reference(k * TS)
        u = controller.update(k * TS, Measurement(position=q.copy()), ref).copy()
        Y = ROBOT.regressor(ref.position, ref.velocity, ref.acceleration)
        error = ref.position - q
        error_dot = 0.0 * error if previous_error is None else (error - previous_error) / TS
        feedback = 8000.0 * error + 100.0 * error_dot
        assert_allclose(u, Y @ phi + feedback, rtol=1e-10, atol=1e-10)
        w = feedback if cutoff_hz is None else A * w + (1.0 - A) * feedback
        phi = phi + TS * np.array(K) * (Y.T @ w)
        rtol = 1e-12 if cutoff_hz is None else 1e-10  # the filter adds a few roundings
        assert_allclose(controller.internal_state(), phi, rtol=rtol, atol=1e-15)
        previous_error = error


def test_reference_without_task_fields_uses_the_joint_regressor() -> None:
    """Without the task pose the regressor is evaluated from (q_d, q_dot_d, q_ddot_d) by FK."""
    with_task = build_controller("affpd", ROBOT, GAINS, TS)
    without = build_controller("affpd", ROBOT, GAINS, TS)
    for k, q in enumerate(measurements()):
        u1 = with_task.update(k * TS, Measurement(position=q.copy()), reference(k * TS)).copy()
        u2 = without.update(k * TS, Measurement(position=q.copy()), reference(k * TS, False))
        assert_allclose(u1, u2, rtol=1e-10, atol=1e-10)


def test_estimates_are_named_and_reset_to_the_initial_vector() -> None:
    """internal_state names the six estimates; reset restores initial_phi."""
    initial = [0.5, 0.2, 0.5, 0.025, 0.04, 0.1]
    controller = build_controller("affpd", ROBOT, {**GAINS, "initial_phi": initial}, TS)
    assert controller.internal_state_names() == (
        "phi_hat_MTP", "phi_hat_MUTP", "phi_hat_Ms", "phi_hat_Ia", "phi_hat_ma_ra",
        "phi_hat_m_load")
    controller.update(0.0, Measurement(position=measurements()[0]), reference(0.0))
    assert not np.allclose(controller.internal_state(), initial)
    controller.reset()
    assert_allclose(controller.internal_state(), initial)


def test_zero_adaptation_gain_is_a_fixed_feedforward() -> None:
    """With K = 0 the estimate never moves."""
    controller = build_controller("affpd", ROBOT, {**GAINS, "adaptation_gain": 0.0}, TS)
    for k, q in enumerate(measurements()):
        controller.update(k * TS, Measurement(position=q), reference(k * TS))
    assert_allclose(controller.internal_state(), ROBOT.paper_parameters.vector())


def test_bad_adaptation_gains_are_refused() -> None:
    """Five K entries, a negative K, inverted limits or a negative initial mass are refused."""
    with pytest.raises(ConfigError, match=r"adaptation_gain: expected 1 or 6 values, got 5"):
        build_controller("affpd", ROBOT, {**GAINS, "adaptation_gain": K[:5]}, TS)
    with pytest.raises(GainError, match=r"adaptation_gain: gains must be >= 0"):
        build_controller("affpd", ROBOT, {**GAINS, "adaptation_gain": [-1.0, *K[1:]]}, TS)
    with pytest.raises(ConfigError, match="limits inverted"):
        build_controller("affpd", ROBOT, {**GAINS, "output_lower": 5.0, "output_upper": -5.0},
                         TS)
    with pytest.raises(ConfigError, match=r"initial_phi: values must be finite and >= 0"):
        build_controller("affpd", ROBOT, {**GAINS, "initial_phi": [0.6, 0.25, 0.6, 0.03, 0.05,
                                                                   -1.0]}, TS)


def test_nan_measurement_is_refused() -> None:
    """A NaN encoder angle raises ControllerInputError and leaves the estimate untouched."""
    controller = build_controller("affpd", ROBOT, GAINS, TS)
    with pytest.raises(ControllerInputError, match="NaN"):
        controller.update(0.0, Measurement(position=np.full(4, np.nan)), reference(0.0))
    assert_allclose(controller.internal_state(), ROBOT.paper_parameters.vector())


def test_config_round_trips_through_its_mapping() -> None:
    """config_to_mapping then config_from_mapping gives the same gains and start vector."""
    cls = type(build_controller("affpd", ROBOT, GAINS, TS))
    config = cls.config_from_mapping(GAINS, "affpd", ROBOT)
    again = cls.config_from_mapping(cls.config_to_mapping(config), "affpd", ROBOT)
    assert_allclose(again.adaptation_gain, config.adaptation_gain)
    assert_allclose(again.initial_phi, config.initial_phi)


@pytest.mark.parametrize("name", ["veloce_p2p_affpd_payload", "veloce_p2p_affpd_separated_payload"])
def test_unknown_payload_is_learned_into_the_translating_mass(name: str) -> None:
    """With a hidden 1 kg payload, 0.6 s of the cycle moves MTP + m_load from 0.6 toward 1.6 kg,
    with the paper's adaptation gains and with the slower, filtered ones."""
    experiment = load_experiment(name).with_overrides(duration_s=0.6)
    record = simulate(experiment)
    assert record.status["level"] == "OK"
    names = record.controller_state_names
    total = (record.controller_state[:, names.index("phi_hat_MTP")]
             + record.controller_state[:, names.index("phi_hat_m_load")])
    assert abs(total[0] - 0.6) < 0.05
    assert abs(total[-2] - 1.6) < 0.1


def test_projection_keeps_estimates_inside_their_bounds() -> None:
    """With phi_lower = 0 an update that would push an estimate negative stops it at 0."""
    robot = ROBOT
    gains = {"kp": 8000.0, "kd": 100.0, "adaptation_gain": [1e9] * 6, "phi_lower": [0.0] * 6}
    controller = build_controller("affpd", robot, gains, TS)
    X = np.array([0.02, -0.01, -0.7, 0.2])
    q = robot.ik(X)
    reference = Reference(position=q, velocity=np.zeros(4), acceleration=np.full(4, 50.0),
                          task_position=X, task_velocity=np.zeros(4),
                          task_acceleration=np.array([3.0, -2.0, 1.0, 5.0]))
    for k in range(3):
        controller.update(k * 1e-4, Measurement(position=q + 0.01 * (-1) ** k), reference)
    assert np.all(controller.estimate >= 0.0)
    assert np.any(controller.estimate == 0.0)


def test_inverted_projection_bounds_are_refused() -> None:
    """phi_lower above phi_upper is a configuration error naming the field."""
    with pytest.raises(ConfigError, match="phi_lower: projection bounds inverted"):
        build_controller("affpd", ROBOT,
                         {"kp": 1.0, "kd": 1.0, "adaptation_gain": 1.0, "phi_lower": 1.0,
                          "phi_upper": 0.5}, 1e-4)


# -- low-pass filter of the adaptation signal (eq 11') ----------------------------------------


def test_zoh_low_pass_matches_a_hand_calculation() -> None:
    """Two steps of w_k = a w_k-1 + (1 - a) x_k with a = exp(-2 pi f_c Ts), from w = 0."""
    lp = ZohLowPass(2, FC, TS)
    x0, x1 = np.array([1.0, -2.0]), np.array([0.5, 4.0])
    assert_allclose(lp.pole(TS), A, rtol=1e-15, atol=0.0)
    assert_allclose(A, 0.98751226, rtol=1e-8, atol=0.0)  # 1 - x + x^2/2 - x^3/6, x = 0.0125664
    w0 = lp.step(x0, TS).copy()
    assert_allclose(w0, (1.0 - A) * x0, rtol=1e-14, atol=0.0)
    w1 = lp.step(x1, TS).copy()
    assert_allclose(w1, A * (1.0 - A) * x0 + (1.0 - A) * x1, rtol=1e-14, atol=0.0)
    lp.reset()
    assert_allclose(lp.state, 0.0, rtol=0.0, atol=0.0)


def test_zoh_low_pass_step_response_is_the_exact_exponential() -> None:
    """After n unit-step samples w = 1 - exp(-2 pi f_c n Ts), the sampled continuous response."""
    lp = ZohLowPass(1, FC, TS)
    for _ in range(500):
        w = lp.step(np.ones(1), TS)
    assert_allclose(w, 1.0 - math.exp(-2.0 * math.pi * FC * 500 * TS), rtol=1e-12, atol=0.0)


def test_bad_adaptation_filter_cutoffs_are_refused() -> None:
    """A zero, negative, non-finite, non-numeric or at/above-Nyquist cutoff is a ConfigError."""
    for bad in (0.0, -5.0, float("inf"), float("nan")):
        with pytest.raises(ConfigError, match=r"adaptation_filter_hz: .*cutoff must be finite"
                                              r" and > 0 Hz|adaptation_filter_hz: must be finite"):
            build_controller("affpd", ROBOT, {**GAINS, "adaptation_filter_hz": bad}, TS)
    with pytest.raises(ConfigError, match=r"adaptation_filter_hz: expected a number"):
        build_controller("affpd", ROBOT, {**GAINS, "adaptation_filter_hz": "fast"}, TS)
    for bad in (5000.0, 6000.0):
        with pytest.raises(ConfigError, match=r"adaptation_filter_hz: cutoff .* Hz must be below "
                                              r"the Nyquist frequency 5000 Hz"):
            build_controller("affpd", ROBOT, {**GAINS, "adaptation_filter_hz": bad}, TS)
    build_controller("affpd", ROBOT, {**GAINS, "adaptation_filter_hz": 4999.0}, TS)


def _drive(controller, steps: int = 40) -> list[np.ndarray]:
    """Feed ``steps`` encoder samples that wander +-1 count around the reference; estimates."""
    rng = np.random.default_rng(4)
    count = COUNT
    out = []
    for k in range(steps):
        ref = reference(k * TS)
        q = ref.position - np.array([3e-6, -2e-6, 1e-6, 5e-7]) + count * rng.integers(-1, 2, 4)
        controller.update(k * TS, Measurement(position=q), ref)
        out.append(controller.internal_state().copy())
    return out


def test_without_the_filter_the_law_is_eq_11_exactly() -> None:
    """Without adaptation_filter_hz (absent or null), Phi_k+1 = Phi_k + Ts K Y_k^T tau_FB,k."""
    for gains in (GAINS, {**GAINS, "adaptation_filter_hz": None}):
        controller = build_controller("affpd", ROBOT, gains, TS)
        assert "adaptation_filter_hz" not in type(controller).config_to_mapping(controller.config)
        rng = np.random.default_rng(4)
        count = COUNT
        phi = ROBOT.paper_parameters.vector()
        previous = None
        for k in range(40):
            ref = reference(k * TS)
            q = ref.position - np.array([3e-6, -2e-6, 1e-6, 5e-7]) + count * rng.integers(-1, 2, 4)
            controller.update(k * TS, Measurement(position=q), ref)
            Y = ROBOT.regressor_task(ref.task_position, ref.task_acceleration, ref.position,
                                     ref.acceleration)
            error = ref.position - q
            error_dot = np.zeros(4) if previous is None else (error - previous) / TS
            phi = phi + (TS * np.array(K)) * (Y.T @ (8000.0 * error + 100.0 * error_dot))
            previous = error
            assert_allclose(controller.internal_state(), phi, rtol=1e-12, atol=1e-15)


def test_filter_attenuates_quantization_noise_in_the_estimates() -> None:
    """Under +-1-count encoder noise the 20 Hz filter cuts the step-to-step estimate jitter 10x."""
    plain = np.diff(_drive(build_controller("affpd", ROBOT, GAINS, TS)), axis=0)
    filtered = np.diff(_drive(build_controller("affpd", ROBOT,
                                               {**GAINS, "adaptation_filter_hz": FC}, TS)),
                       axis=0)
    ratio = np.sqrt(np.mean(filtered ** 2, axis=0)) / np.sqrt(np.mean(plain ** 2, axis=0))
    assert np.all(ratio < 0.1), ratio
    assert_allclose(ratio, 0.0, rtol=0.0, atol=0.1)


def test_filter_state_resets_and_survives_an_unchanged_cutoff() -> None:
    """reset() zeroes w; set_config with the same cutoff keeps it, a new cutoff restarts it."""
    controller = build_controller("affpd", ROBOT, {**GAINS, "adaptation_filter_hz": FC}, TS)
    _drive(controller, 5)
    state = controller._filter.state.copy()
    assert np.any(state != 0.0)
    cls = type(controller)
    controller.set_config(cls.config_from_mapping({**GAINS, "adaptation_filter_hz": FC},
                                                  "affpd.gains", ROBOT))
    assert_allclose(controller._filter.state, state, rtol=0.0, atol=0.0)
    controller.set_config(cls.config_from_mapping({**GAINS, "adaptation_filter_hz": 50.0},
                                                  "affpd.gains", ROBOT))
    assert_allclose(controller._filter.state, 0.0, rtol=0.0, atol=0.0)
    controller.reset()
    _drive(controller, 3)
    assert np.any(controller._filter.state != 0.0)
    controller.reset()
    assert_allclose(controller._filter.state, 0.0, rtol=0.0, atol=0.0)


def test_filter_cutoff_round_trips_through_the_mapping() -> None:
    """adaptation_filter_hz survives config_to_mapping / config_from_mapping."""
    cls = type(build_controller("affpd", ROBOT, GAINS, TS))
    config = cls.config_from_mapping({**GAINS, "adaptation_filter_hz": FC}, "affpd", ROBOT)
    again = cls.config_from_mapping(cls.config_to_mapping(config), "affpd", ROBOT)
    assert again.adaptation_filter_hz == FC
