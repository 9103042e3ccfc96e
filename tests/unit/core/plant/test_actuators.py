"""Effort sources, actuator groups from YAML and the bank that addresses them together."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.actuators import ActuatorBank, EffortSource, actuator_groups
from pkm_ros.core.plant.dc_motor import DcMotorBallScrew
from pkm_ros.core.robots import load_robot

PLANAR = load_robot("planar2dof").mechanism()
STEWART = load_robot("stewart")


def limit(value: float, unit: str = "N") -> dict[str, object]:
    """An effort limit entry."""
    return {"value": value, "unit": unit, "source": "test"}


def test_effort_source_saturates_symmetrically() -> None:
    """Efforts beyond +-limit are clipped to the limit, others pass unchanged."""
    source = EffortSource(np.array([10.0, 5.0]))
    source.latch(np.array([12.0, -3.0]))
    assert_allclose(source.effort, [10.0, -3.0])


def test_effort_source_refuses_non_positive_limits() -> None:
    """A zero or negative limit is a configuration error."""
    with pytest.raises(ConfigError):
        EffortSource(np.array([0.0]))


def test_one_mapping_makes_one_group_of_every_actuator() -> None:
    """A single mapping covers all actuators, with its command kind."""
    groups = actuator_groups({"type": "force_source", "effort_limit": limit(40.0)}, "a", PLANAR)
    assert len(groups) == 1 and groups[0].command_kind == "effort"
    assert groups[0].indices.tolist() == [0, 1]


def test_groups_route_their_commands_and_efforts() -> None:
    """Two groups with different limits each saturate their own actuators in a full vector."""
    groups = actuator_groups([
        {"actuators": ["d3"], "type": "force_source", "effort_limit": limit(2.0)},
        {"actuators": ["d1"], "type": "force_source", "effort_limit": limit(5.0)},
    ], "a", PLANAR)
    bank = ActuatorBank(groups, 2)
    bank.latch(np.array([9.0, -9.0]))
    assert_allclose(bank.effort, [5.0, -2.0])
    assert bank.current is None


@pytest.mark.parametrize("groups, message", [
    ([{"actuators": ["d1"], "type": "force_source", "effort_limit": limit(1.0)}], "d3 is in no"),
    ([{"actuators": ["d1", "d1"], "type": "force_source", "effort_limit": limit(1.0)}],
     "already in group"),
    ([{"actuators": ["d9"], "type": "force_source", "effort_limit": limit(1.0)}],
     "unknown actuator"),
])
def test_group_lists_must_cover_each_actuator_once(groups: list, message: str) -> None:
    """A missing, repeated or unknown actuator in the group list is refused by name."""
    with pytest.raises(ConfigError, match=message):
        actuator_groups(groups, "a", PLANAR)


def test_types_must_fit_the_joint_and_units_the_type() -> None:
    """A direct drive on a prismatic joint, N*m on a force source, or an unknown key fail."""
    with pytest.raises(ConfigError, match="needs a revolute joint"):
        actuator_groups({"type": "direct_drive", "effort_limit": limit(1.0, "N*m")}, "a", PLANAR)
    with pytest.raises(ConfigError, match="unit"):
        actuator_groups({"type": "force_source", "effort_limit": limit(1.0, "N*m")}, "a", PLANAR)
    with pytest.raises(ConfigError, match="unknown key 'kp'"):
        actuator_groups({"type": "force_source", "effort_limit": limit(1.0), "kp": 1}, "a",
                        PLANAR)


def test_dc_motor_group_uses_the_mechanisms_transmission() -> None:
    """The Stewart motors see the mechanism's k = 2 pi gamma / Lbs and report currents."""
    mechanism = STEWART.mechanism()
    groups = actuator_groups(STEWART.plant_section["actuators"], "a", mechanism)
    bank = ActuatorBank(groups, 6)
    assert isinstance(groups[0].part, DcMotorBallScrew) and bank.command_kind == "voltage"
    bank.latch(np.full(6, 1.0))
    bank.advance(np.zeros(6), 1e-3)
    kt = STEWART.plant_section["actuators"]["torque_constant"]["value"]
    assert_allclose(bank.effort, kt * mechanism.actuator_ratio * bank.current, rtol=1e-14)
