"""Compliant transmission: dead band, spring-damper, two-mass mode, and the YAML parser."""

from __future__ import annotations

import copy
import math
import re
from typing import Any

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.transmission import (
    CompliantTransmission,
    TransmissionConfig,
    transmission_from_mapping,
)

SRC = "assumed: harmonic drive catalogue class"
MAPPING: dict[str, Any] = {
    "motor_inertia": {"value": 4e-3, "unit": "kg*m^2", "source": SRC},
    "stiffness": {"value": 2e4, "unit": "N*m/rad", "source": SRC},
    "damping": {"value": 5.0, "unit": "N*m*s/rad", "source": SRC},
    "backlash": {"value": 1e-3, "unit": "rad", "source": SRC},
}
K, C, B = 2e4, 5.0, 1e-3


def transmission(n: int, **changes: float) -> CompliantTransmission:
    """n revolute transmissions with the MAPPING values, some replaced."""
    data = copy.deepcopy(MAPPING)
    for key, value in changes.items():
        data[key]["value"] = value
    return CompliantTransmission(transmission_from_mapping(data, "robot.transmission", n, "rad"))


def test_no_effort_inside_the_dead_band() -> None:
    """|d| <= b/2 transmits nothing, even with a velocity difference (no contact)."""
    t = transmission(4)
    d = np.array([0.0, 0.4e-3, -0.5e-3, 0.5e-3])
    effort = t.coupling(d + 1.0, np.array([1.0, -2.0, 3.0, 0.5]), np.ones(4), np.zeros(4))
    assert np.all(effort == 0.0)


def test_spring_and_damper_act_outside_the_dead_band() -> None:
    """|d| > b/2 gives F = k (d - sign(d) b/2) + c (vm - vj)."""
    t = transmission(3)
    qm, vm = np.array([0.3 + 2e-3, -1e-3, 0.0]), np.array([1.0, 0.0, -0.5])
    qj, vj = np.array([0.3, 0.0, 0.0]), np.array([0.5, 0.2, 0.0])
    qj[2] = 0.7e-3  # d = -0.7e-3
    expected = [K * (2e-3 - 0.5e-3) + C * 0.5, K * (-1e-3 + 0.5e-3) + C * -0.2,
                K * (-0.7e-3 + 0.5e-3) + C * -0.5]
    assert_allclose(t.coupling(qm, vm, qj, vj), expected, rtol=1e-12)


def test_spring_part_is_continuous_at_the_edge() -> None:
    """Approaching d = b/2 from outside the spring effort tends to 0: k eps just outside."""
    t = transmission(4)
    eps = np.array([1e-6, 1e-9, 1e-12, -1e-9])
    effort = t.coupling(B / 2 + eps, np.zeros(4), np.zeros(4), np.zeros(4))
    assert_allclose(effort, [K * 1e-6, K * 1e-9, K * 1e-12, 0.0], rtol=1e-3, atol=0)


def test_without_backlash_the_damper_acts_at_zero_deflection() -> None:
    """With b = 0 the transmission is always engaged: F = c dv at d = 0."""
    t = transmission(2, backlash=0.0)
    effort = t.coupling(np.zeros(2), np.array([1.0, -3.0]), np.zeros(2), np.zeros(2))
    assert_allclose(effort, [C, -3.0 * C], rtol=1e-15)


def two_mass(t: CompliantTransmission, joint_inertia: float, d0: float, t_end: float,
             events: Any = None) -> Any:
    """Motor side and a free joint inertia coupled by one transmission, from a deflection d0
    at rest, integrated by solve_ivp (state qm, vm, qj, vj)."""
    jm = float(t.motor_inertia[0])

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        f = float(t.coupling(y[0:1], y[1:2], y[2:3], y[3:4])[0])
        return [y[1], -f / jm, y[3], f / joint_inertia]

    return solve_ivp(rhs, (0.0, t_end), [d0, 0.0, 0.0, 0.0], method="DOP853", rtol=1e-11,
                     atol=1e-14, events=events)


def test_two_masses_oscillate_at_the_predicted_frequency() -> None:
    """Without backlash or damping the deflection oscillates at omega = sqrt(k (1/J_m + 1/J))."""
    t = transmission(1, backlash=0.0, damping=0.0)
    joint_inertia = 0.03
    omega, rate = t.stiffness_bound(np.array([joint_inertia]))
    assert rate[0] == 0.0

    def deflection(_t: float, y: np.ndarray) -> float:
        return y[0] - y[2]

    run = two_mass(t, joint_inertia, 1e-3, 20 * 2 * math.pi / omega[0], deflection)
    crossings = run.t_events[0]
    period = 2.0 * float(np.mean(np.diff(crossings)))
    assert crossings.size >= 39
    assert_allclose(2 * math.pi / period, math.sqrt(K * (1 / 4e-3 + 1 / joint_inertia)),
                    rtol=1e-3)
    assert_allclose(2 * math.pi / period, omega[0], rtol=1e-6)


def test_two_mass_mode_decays_at_half_the_damping_rate() -> None:
    """With damping, successive deflection peaks shrink by exp(-rate/2 T_d), T_d = 2 pi /
    sqrt(omega^2 - rate^2/4)."""
    t = transmission(1, backlash=0.0)
    joint_inertia = 0.03
    omega, rate = t.stiffness_bound(np.array([joint_inertia]))
    assert_allclose(rate, [C * (1 / 4e-3 + 1 / joint_inertia)], rtol=1e-15)

    def relative_speed(_t: float, y: np.ndarray) -> float:  # zero at deflection extrema
        return y[1] - y[3]

    period = 2 * math.pi / math.sqrt(omega[0] ** 2 - rate[0] ** 2 / 4)
    run = two_mass(t, joint_inertia, 1e-3, 6 * period, relative_speed)
    peaks = np.abs(run.y_events[0][:, 0] - run.y_events[0][:, 2])[1:]  # skip the t = 0 start
    assert_allclose(peaks[2:] / peaks[:-2], math.exp(-rate[0] / 2 * period), rtol=1e-6)


def test_backlash_spring_conserves_energy() -> None:
    """Undamped with backlash, the kinetic energy plus k/2 max(|d| - b/2, 0)^2 stays
    constant: the spring part is the gradient of that potential."""
    t = transmission(1, damping=0.0)
    joint_inertia = 0.03
    run = two_mass(t, joint_inertia, 3e-3, 0.05)
    qm, vm, qj, vj = run.y
    spring = np.maximum(np.abs(qm - qj) - B / 2, 0.0)
    energy = 0.5 * 4e-3 * vm**2 + 0.5 * joint_inertia * vj**2 + 0.5 * K * spring**2
    assert_allclose(energy, 0.5 * K * (2.5e-3) ** 2, rtol=1e-6)
    assert np.any(np.abs(qm - qj) < B / 2)  # the run did cross the dead band


def test_prismatic_units_and_absent_backlash() -> None:
    """Prismatic units (kg, N/m, N*s/m) parse, and an absent backlash is 0."""
    data = {"motor_inertia": {"value": [0.5, 0.6], "unit": "kg", "source": SRC},
            "stiffness": {"value": 1e6, "unit": "N/m", "source": SRC},
            "damping": {"value": 0.0, "unit": "N*s/m", "source": SRC}}
    config = transmission_from_mapping(data, "t", 2, "m")
    assert config == TransmissionConfig(config.motor_inertia, config.stiffness, config.damping,
                                        config.backlash)
    assert_allclose(config.motor_inertia, [0.5, 0.6], rtol=0)
    assert np.all(config.backlash == 0.0)


@pytest.mark.parametrize(("key", "field", "bad", "message"), [
    ("motor_inertia", "value", 0.0, "robot.transmission.motor_inertia: values must be > 0"),
    ("stiffness", "value", 0.0, "robot.transmission.stiffness: values must be > 0"),
    ("damping", "value", -1.0, "robot.transmission.damping.value: values must be >= 0"),
    ("backlash", "value", -1e-4, "robot.transmission.backlash.value: values must be >= 0"),
    ("stiffness", "value", float("nan"), "robot.transmission.stiffness.value: values must be"),
    ("stiffness", "unit", "N/m", "robot.transmission.stiffness.unit: expected 'N*m/rad'"),
    ("motor_inertia", "unit", "kg", "robot.transmission.motor_inertia.unit: expected 'kg*m^2'"),
    ("backlash", "source", "", "robot.transmission.backlash.source"),
])
def test_bad_parameters_are_refused(key: str, field: str, bad: Any, message: str) -> None:
    """Non-positive J_m or k, negative c or b, NaN, wrong units and a missing source raise
    ConfigError naming the field."""
    data = copy.deepcopy(MAPPING)
    data[key][field] = bad
    with pytest.raises(ConfigError, match=re.escape(message)):
        transmission_from_mapping(data, "robot.transmission", 2, "rad")


def test_unknown_position_unit_is_refused() -> None:
    """A position unit other than m or rad is refused."""
    with pytest.raises(ConfigError, match="position unit must be m or rad"):
        transmission_from_mapping(MAPPING, "t", 2, "deg")
