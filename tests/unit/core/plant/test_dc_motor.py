"""Coreless DC motor + ball screw with its drive (seed 000 eq 43-46, Table 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.dc_motor import DcMotorBallScrew

R, L, KT, KE = 3.6, 2.2e-4, 0.0117, 0.011745634800260429  # Table 1, units repaired
K = 2.0 * math.pi * 16.0 / 0.002  # [rad/m]
TAU = L / R


def motor(n: int = 1, limit: float = 3.4, supply: float = 48.0) -> DcMotorBallScrew:
    """The Table 1 motor on the seed's transmission."""
    return DcMotorBallScrew(n, resistance_ohm=R, inductance_h=L, torque_constant_n_m_per_a=KT,
                            back_emf_constant_v_s_per_rad=KE, transmission_rad_per_m=K,
                            current_limit_a=limit, supply_voltage_v=supply)


def test_steady_state_current_torque_and_force() -> None:
    """At constant speed the current settles at (v - Ke w)/R, torque Kt i, leg force Kt k i."""
    m = motor()
    v, leg_speed = np.array([12.0]), np.array([0.01])  # [V], [m/s] -> w = 502.7 rad/s
    for _ in range(200):
        force = m.substep(v, np.zeros(1), leg_speed, 1e-4)
    i_ss = (12.0 - KE * K * 0.01) / R
    assert_allclose(m.current, [i_ss], rtol=1e-12)
    assert_allclose(m.torque, [KT * i_ss], rtol=1e-12)
    assert_allclose(force, [KT * K * i_ss], rtol=1e-12)


def test_step_response_reaches_63_percent_at_one_time_constant() -> None:
    """From rest, a voltage step gives i(L/R) = (1 - 1/e) v/R, in any number of substeps."""
    for n in (1, 7, 100):
        m = motor()
        for _ in range(n):
            m.substep(np.array([2.0]), np.zeros(1), np.zeros(1), TAU / n)
        assert_allclose(m.current, [(1.0 - math.exp(-1.0)) * 2.0 / R], rtol=1e-12)


def test_discretisation_is_exact_for_a_held_back_emf() -> None:
    """One substep of h equals 13 substeps of h/13 and the closed form of eq 45."""
    i0, v, w = 0.3, 5.0, 200.0
    coarse, fine = motor(), motor()
    coarse.current[:] = i0
    fine.current[:] = i0
    h = 3.7e-4
    coarse.substep(np.array([v]), np.zeros(1), np.array([w / K]), h)
    for _ in range(13):
        fine.substep(np.array([v]), np.zeros(1), np.array([w / K]), h / 13)
    i_ss = (v - KE * w) / R
    exact = i_ss + (i0 - i_ss) * math.exp(-h / TAU)
    assert_allclose(coarse.current, [exact], rtol=1e-13)
    assert_allclose(fine.current, [exact], rtol=1e-12)


def test_force_is_the_substep_mean_of_the_current() -> None:
    """The returned force is Kt k times the time average of i(t) over the substep."""
    m = motor()
    m.current[:] = -0.2
    h = 2e-4
    force = m.substep(np.array([3.0]), np.zeros(1), np.zeros(1), h)
    t = np.linspace(0.0, h, 200001)
    i_ss = 3.0 / R
    current = i_ss + (-0.2 - i_ss) * np.exp(-t / TAU)
    mean = np.sum(0.5 * (current[1:] + current[:-1]) * np.diff(t)) / h
    assert_allclose(force, [KT * K * mean], rtol=1e-9)


def test_huge_substep_is_stable_and_lands_on_the_steady_state() -> None:
    """A substep of 100 L/R lands on v/R without overshoot (the explicit Euler would blow up)."""
    m = motor()
    m.substep(np.array([3.0]), np.zeros(1), np.zeros(1), 100 * TAU)
    assert_allclose(m.current, [3.0 / R], rtol=1e-12)


def test_supply_limits_the_applied_voltage() -> None:
    """+-100 V commands are applied as the +-48 V supply (current limit not reached)."""
    m = motor(n=2, limit=100.0)
    m.substep(np.array([100.0, -100.0]), np.zeros(2), np.zeros(2), 1e-5)
    assert_allclose(m.voltage, [48.0, -48.0], rtol=0)


def test_drive_holds_the_current_limit_within_every_substep() -> None:
    """A 48 V step never drives |i| past 3.4 A; the drive lowers v so i ends at the limit."""
    m = motor(n=2)
    h = 1e-4
    peak = 0.0
    for _ in range(20):
        i0 = m.current.copy()
        m.substep(np.array([48.0, -48.0]), np.zeros(2), np.zeros(2), h)
        # inside the substep i(t) follows the applied voltage exactly: sample it finely
        t = np.linspace(0.0, h, 101)[:, None]
        i_ss = m.voltage / R
        inside = i_ss + (i0 - i_ss) * np.exp(-t / TAU)
        peak = max(peak, float(np.max(np.abs(inside))))
    assert peak <= 3.4 + 1e-12
    assert_allclose(m.current, [3.4, -3.4], rtol=1e-12)
    assert_allclose(m.voltage, [3.4 * R, -3.4 * R], rtol=1e-9)  # at standstill, R i_max


def test_reset_zeroes_current_voltage_and_force() -> None:
    """reset() forgets the electrical state."""
    m = motor()
    m.substep(np.array([5.0]), np.zeros(1), np.zeros(1), 1e-4)
    m.reset()
    assert np.all(m.current == 0.0) and np.all(m.voltage == 0.0) and np.all(m.effort == 0.0)


@pytest.mark.parametrize("field", ["resistance_ohm", "inductance_h", "current_limit_a",
                                   "supply_voltage_v"])
def test_non_positive_parameters_are_refused(field: str) -> None:
    """Zero, negative or NaN motor parameters raise ConfigError naming the field."""
    kwargs = dict(resistance_ohm=R, inductance_h=L, torque_constant_n_m_per_a=KT,
                  back_emf_constant_v_s_per_rad=KE, transmission_rad_per_m=K,
                  current_limit_a=3.4, supply_voltage_v=48.0)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ConfigError, match=field):
            DcMotorBallScrew(1, **{**kwargs, field: bad})


def test_non_positive_substep_is_refused() -> None:
    """dt <= 0 raises ConfigError."""
    with pytest.raises(ConfigError, match="substep"):
        motor().substep(np.ones(1), np.zeros(1), np.zeros(1), 0.0)


def test_interface_matches_the_force_source_duck_type() -> None:
    """command_kind 'voltage', stateful, and substep returns one force per motor."""
    m = motor(n=6)
    assert m.command_kind == "voltage" and m.stateless is False
    assert m.substep(np.ones(6), np.zeros(6), np.zeros(6), 1e-4).shape == (6,)
