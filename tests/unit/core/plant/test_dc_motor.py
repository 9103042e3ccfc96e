"""Coreless DC motor + ball screw with its drive (seed 000 eq 43-46, Table 1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.dc_motor import DcMotorBallScrew, DcMotorConfig, dc_motor_from_mapping

R, L, KT, KE = 3.6, 2.2e-4, 0.0117, 0.011745634800260429  # Table 1, units repaired
K = 2.0 * math.pi * 16.0 / 0.002  # [rad/m]
TAU = L / R
CONFIG = dict(resistance_ohm=R, inductance_h=L, torque_constant_n_m_per_a=KT,
              back_emf_constant_v_s_per_rad=KE, current_limit_a=3.4, supply_voltage_v=48.0)


def motor(n: int = 1, limit: float = 3.4, supply: float = 48.0) -> DcMotorBallScrew:
    """The Table 1 motor on the seed's transmission."""
    config = DcMotorConfig(**{**CONFIG, "current_limit_a": limit, "supply_voltage_v": supply})
    return DcMotorBallScrew(config, np.full(n, K))


def drive(m: DcMotorBallScrew, volts: float | list[float], speed: float, dt: float) -> None:
    """Latch a voltage and advance over dt at a held leg speed [m/s]."""
    n = m.current.size
    m.latch(np.broadcast_to(np.asarray(volts, dtype=float), (n,)).copy())
    m.advance(np.full(n, speed), dt)


def test_steady_state_current_torque_and_force() -> None:
    """At constant speed the current settles at (v - Ke w)/R, torque Kt i, leg force Kt k i."""
    m = motor()
    for _ in range(200):
        drive(m, 12.0, 0.01, 1e-4)  # w = 502.7 rad/s
    i_ss = (12.0 - KE * K * 0.01) / R
    assert_allclose(m.current, [i_ss], rtol=1e-12)
    assert_allclose(m.torque, [KT * i_ss], rtol=1e-12)
    assert_allclose(m.effort, [KT * K * i_ss], rtol=1e-12)


def test_step_response_reaches_63_percent_at_one_time_constant() -> None:
    """From rest, a voltage step gives i(L/R) = (1 - 1/e) v/R, in any number of steps."""
    for n in (1, 7, 100):
        m = motor()
        for _ in range(n):
            drive(m, 2.0, 0.0, TAU / n)
        assert_allclose(m.current, [(1.0 - math.exp(-1.0)) * 2.0 / R], rtol=1e-12)


def test_discretisation_is_exact_for_a_held_back_emf() -> None:
    """One step of h equals 13 steps of h/13 and the closed form of eq 45."""
    i0, v, w = 0.3, 5.0, 200.0
    coarse, fine = motor(), motor()
    coarse.current[:] = i0
    fine.current[:] = i0
    h = 3.7e-4
    drive(coarse, v, w / K, h)
    for _ in range(13):
        drive(fine, v, w / K, h / 13)
    i_ss = (v - KE * w) / R
    exact = i_ss + (i0 - i_ss) * math.exp(-h / TAU)
    assert_allclose(coarse.current, [exact], rtol=1e-13)
    assert_allclose(fine.current, [exact], rtol=1e-12)


def test_effort_is_the_force_of_the_present_current() -> None:
    """After each advance the joint force is eta Kt k times the current at that instant."""
    m = motor()
    drive(m, 3.0, 0.002, 7e-5)
    assert_allclose(m.effort, KT * K * m.current, rtol=1e-15)


def test_huge_step_is_stable_and_lands_on_the_steady_state() -> None:
    """A step of 100 L/R lands on v/R without overshoot (the explicit Euler would blow up)."""
    m = motor()
    drive(m, 3.0, 0.0, 100 * TAU)
    assert_allclose(m.current, [3.0 / R], rtol=1e-12)


def test_supply_limits_the_applied_voltage() -> None:
    """+-100 V commands are applied as the +-48 V supply (current limit not reached)."""
    m = motor(n=2, limit=100.0)
    drive(m, [100.0, -100.0], 0.0, 1e-5)
    assert_allclose(m.voltage, [48.0, -48.0], rtol=0)


def test_drive_holds_the_current_limit_within_every_step() -> None:
    """A 48 V step never drives |i| past 3.4 A; the drive lowers v so i ends at the limit."""
    m = motor(n=2)
    h = 1e-4
    peak = 0.0
    for _ in range(20):
        i0 = m.current.copy()
        drive(m, [48.0, -48.0], 0.0, h)
        # inside the step i(t) follows the applied voltage exactly: sample it finely
        t = np.linspace(0.0, h, 101)[:, None]
        i_ss = m.voltage / R
        inside = i_ss + (i0 - i_ss) * np.exp(-t / TAU)
        peak = max(peak, float(np.max(np.abs(inside))))
    assert peak <= 3.4 + 1e-12
    assert_allclose(m.current, [3.4, -3.4], rtol=1e-12)
    assert_allclose(m.voltage, [3.4 * R, -3.4 * R], rtol=1e-9)  # at standstill, R i_max


def test_reset_zeroes_current_voltage_force_and_command() -> None:
    """reset() forgets the electrical state and the latched command."""
    m = motor()
    drive(m, 5.0, 0.0, 1e-4)
    m.reset()
    m.advance(np.zeros(1), 1e-4)
    assert np.all(m.current == 0.0) and np.all(m.voltage == 0.0) and np.all(m.effort == 0.0)


@pytest.mark.parametrize("field", ["resistance_ohm", "inductance_h", "current_limit_a",
                                   "supply_voltage_v"])
def test_non_positive_parameters_are_refused(field: str) -> None:
    """Zero, negative or NaN motor parameters raise ConfigError naming the field."""
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ConfigError, match=field):
            DcMotorConfig(**{**CONFIG, field: bad})


def test_non_positive_transmission_and_step_are_refused() -> None:
    """A transmission <= 0 and a step dt <= 0 raise ConfigError."""
    with pytest.raises(ConfigError, match="transmission"):
        DcMotorBallScrew(DcMotorConfig(**CONFIG), np.array([0.0]))
    with pytest.raises(ConfigError, match="step"):
        motor().advance(np.zeros(1), 0.0)


def test_yaml_mapping_needs_unit_and_source() -> None:
    """The YAML reader takes {value, unit, source} entries and refuses a wrong unit."""
    entries = {key: {"value": value, "unit": unit, "source": "test"}
               for key, unit, value in (("resistance", "ohm", R), ("inductance", "H", L),
                                        ("torque_constant", "N*m/A", KT),
                                        ("back_emf_constant", "V*s/rad", KE),
                                        ("current_limit", "A", 3.4),
                                        ("supply_voltage", "V", 48.0))}
    assert dc_motor_from_mapping(entries, "m") == DcMotorConfig(**CONFIG)
    with pytest.raises(ConfigError, match=r"inductance\.unit"):
        dc_motor_from_mapping({**entries, "inductance": {**entries["inductance"],
                                                         "unit": "mH"}}, "m")
