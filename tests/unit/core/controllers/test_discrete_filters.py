"""Tustin first-order sections (the seed 000 eq-50 compensator and the speed low-pass)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.controllers.discrete_filters import TustinFirstOrder, tustin_frequency_response
from pkm_ros.core.errors import ConfigError

TS = 1e-4


def steady_response(section: TustinFirstOrder, omega: float, periods: int = 40) -> complex:
    """Complex gain of the section at omega [rad/s], fitted on the last period of a sine run."""
    per_period = round(2 * np.pi / omega / TS)
    n = periods * per_period
    t = np.arange(n) * TS
    y = np.empty(n)
    for k in range(n):
        y[k] = section.step(np.array([np.sin(omega * t[k])]))[0]
    last = slice(n - per_period, n)
    basis = np.column_stack([np.sin(omega * t[last]), np.cos(omega * t[last])])
    a, b = np.linalg.lstsq(basis, y[last], rcond=None)[0]
    return complex(a, b)  # y = a sin + b cos = Im{(a + j b) e^{j w t}}


@pytest.mark.parametrize("omega", [2 * np.pi * 50.0, 2 * np.pi * 400.0])
def test_simulated_response_equals_the_prewarped_continuous_one(omega: float) -> None:
    """A sine through the lead-lag has the gain and phase of H(j (2/Ts) tan(w Ts/2))."""
    t1, t2 = 2e-3, 5e-4
    measured = steady_response(TustinFirstOrder.lead_lag([t1], [t2], TS), omega, periods=20)
    expected = tustin_frequency_response(t1, 1.0, t2, 1.0, TS, np.array([omega]))[0]
    assert_allclose(abs(measured), abs(expected), rtol=1e-6)
    assert_allclose(np.angle(measured), np.angle(expected), atol=1e-6)


def test_z_domain_response_equals_the_prewarped_formula() -> None:
    """(b0 + b1 z^-1)/(1 + a1 z^-1) at z = e^{j w Ts} equals the prewarped H(s) exactly."""
    section = TustinFirstOrder.lead_lag([20.0], [0.8], TS)
    omega = np.array([0.01, 1.2566, 100.0, 3e4])
    z_inv = np.exp(-1j * omega * TS)
    direct = (section.b0 + section.b1 * z_inv) / (1.0 + section.a1 * z_inv)
    assert_allclose(direct, tustin_frequency_response(20.0, 1.0, 0.8, 1.0, TS, omega),
                    rtol=1e-9)


def test_at_the_trajectory_frequency_the_compensator_is_the_continuous_one() -> None:
    """At 0.2 Hz and 10 kHz the warping is negligible: |C| = 17.7, phase +43 deg."""
    omega = 2 * np.pi * 0.2
    section = TustinFirstOrder.lead_lag([20.0], [0.8], TS)
    z_inv = np.exp(-1j * omega * TS)
    direct = ((section.b0 + section.b1 * z_inv) / (1.0 + section.a1 * z_inv))[0]
    continuous = (1 + 20.0j * omega) / (1 + 0.8j * omega)
    assert_allclose(direct, continuous, rtol=1e-9)
    assert_allclose(abs(continuous), 17.74, rtol=1e-3)


def test_dc_gain_and_step_response() -> None:
    """Lead-lag DC gain is 1; its step response starts at b0 ~ T1/T2 and settles at 1."""
    section = TustinFirstOrder.lead_lag([2e-3, 1e-3], [1e-3, 2e-3], TS)
    assert_allclose(section.dc_gain, [1.0, 1.0], rtol=1e-14)
    first = section.step(np.ones(2)).copy()
    assert_allclose(first, [(1 + 2 * 2e-3 / TS) / (1 + 2 * 1e-3 / TS),
                            (1 + 2 * 1e-3 / TS) / (1 + 2 * 2e-3 / TS)], rtol=1e-14)
    for _ in range(2000):
        last = section.step(np.ones(2))
    assert_allclose(last, [1.0, 1.0], rtol=1e-9)


def test_low_pass_step_response_by_hand() -> None:
    """Step response y_k = 1 - (1 - b0) p^k, p = (2 tau - Ts)/(2 tau + Ts) ~ exp(-Ts/tau)."""
    tau = 1e-2
    section = TustinFirstOrder.low_pass([tau], TS)
    b0 = TS / (2 * tau + TS)
    pole = (2 * tau - TS) / (2 * tau + TS)
    for k in range(200):
        assert_allclose(section.step(np.ones(1)), [1 - (1 - b0) * pole ** k], rtol=1e-13)
    assert_allclose(pole, np.exp(-TS / tau), rtol=1e-6)  # Tustin: error (Ts/tau)^3 / 12


def test_reset_to_a_steady_input() -> None:
    """reset(x0) makes a constant input x0 come out unchanged from the first sample."""
    section = TustinFirstOrder.lead_lag([0.5], [0.05], TS)
    section.reset(3.0)
    assert_allclose(section.step(np.array([3.0])), [3.0], rtol=1e-12)


@pytest.mark.parametrize("t1, t2", [(0.0, 1.0), (1.0, -1.0), (float("nan"), 1.0)])
def test_invalid_time_constants_are_refused(t1: float, t2: float) -> None:
    """T1, T2 must be finite and > 0."""
    with pytest.raises(ConfigError, match="time constants"):
        TustinFirstOrder.lead_lag([t1], [t2], TS)


def test_non_positive_period_is_refused() -> None:
    """Ts <= 0 is refused."""
    with pytest.raises(ConfigError, match="period"):
        TustinFirstOrder.low_pass([1.0], 0.0)
