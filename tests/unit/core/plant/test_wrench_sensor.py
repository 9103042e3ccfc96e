"""Force/torque sensor measurement: gravity-compensated tare, frame, noise, quantisation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.wrench_sensor import (
    WrenchSensor,
    subtree_mass_com,
    wrench_sensor_from_mapping,
)
from pkm_ros.core.robots import load_robot
from pkm_ros.core.robots.h4_chain import build_pinocchio, chain_state

ROBOT = load_robot("h4")
G = np.array([0.0, 0.0, -9.81])


def sensor(**entries) -> WrenchSensor:
    """A sensor in the table joint reading in the joint frame, with ``entries`` added."""
    config = wrench_sensor_from_mapping({"name": "wrist", "joint": "table", **entries},
                                        "h4.plant.sensors.force_torque[0]")
    return WrenchSensor(config, pin.SE3.Identity(), 4.0, np.array([0.0, 0.0, 0.02]), G)


def static_table_reading(alpha: float, push: np.ndarray | None = None,
                         at: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Exact wrench across the H-4 table joint at rest at alpha (Newton-Euler), optionally
    with a force ``push`` on the workpiece at world point ``at``; also R_wj and the distal
    mass and centre of mass."""
    model, _, layout = build_pinocchio(ROBOT)
    data = model.createData()
    X = np.array([0.0, 0.0, 0.12, 0.0, alpha])
    Q, _ = chain_state(ROBOT, model, layout, X, np.zeros(5))
    pin.forwardKinematics(model, data, Q)
    fext = pin.StdVec_Force([pin.Force.Zero() for _ in range(model.njoints)])
    oMt = data.oMi[layout.table]
    if push is not None:
        local = oMt.rotation.T @ push
        fext[layout.table] = pin.Force(local, np.cross(oMt.actInv(at), local))
    zero = np.zeros(model.nv)
    pin.rnea(model, data, Q, zero, zero, fext)
    return (data.f[layout.table].vector.copy(), oMt.rotation.copy(),
            subtree_mass_com(model, data, layout.table))


@pytest.mark.parametrize("alpha", [0.0, 0.3, -0.6])
def test_tare_removes_the_distal_weight_at_every_table_angle(alpha: float) -> None:
    """With the table's and workpiece's mass and centre of mass from the model, the tared
    reading of the table at rest is zero whatever alpha (the weight turns in the frame)."""
    raw, R, (mass, com) = static_table_reading(alpha)
    assert_allclose(mass, ROBOT.params.table_mass_kg + ROBOT.params.workpiece_mass_kg)
    assert_allclose(com, ROBOT.params.workpiece_com_m * 1.0 / 4.0, atol=1e-15)
    part = WrenchSensor(wrench_sensor_from_mapping({"name": "w", "joint": "table"}, "s"),
                        pin.SE3.Identity(), mass, com, G)
    assert np.linalg.norm(raw) > 30.0  # 4 kg of weight before the tare
    assert_allclose(part.read(raw, R), 0.0, atol=1e-12)


def test_tared_reading_is_the_contact_force_on_the_tool() -> None:
    """A force -f on the workpiece (the tool pushing it) reads f and its moment about the
    pivot, (c - pivot) x f, in the table frame."""
    f_tool = np.array([20.0, -5.0, 90.0])
    at = np.array([0.01, 0.02, 0.12])
    raw, R, (mass, com) = static_table_reading(0.25, -f_tool, at)
    part = WrenchSensor(wrench_sensor_from_mapping({"name": "w", "joint": "table"}, "s"),
                        pin.SE3.Identity(), mass, com, G)
    reading = part.read(raw, R)
    assert_allclose(reading[:3], R.T @ f_tool, atol=1e-12)
    assert_allclose(reading[3:], R.T @ np.cross(at - ROBOT.params.table_pivot_m, f_tool),
                    atol=1e-12)


def test_reading_is_expressed_in_the_sensor_frame() -> None:
    """A sensor frame rotated by 90 deg about z and offset by p reads R^T f and
    R^T (m - p x f)."""
    config = wrench_sensor_from_mapping({"name": "w", "joint": "table", "tare": "none"}, "s")
    placement = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, np.pi / 2), np.array([0.0, 0.0, 0.05]))
    part = WrenchSensor(config, placement, 0.0, np.zeros(3), G)
    w = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    expected = placement.actInv(pin.Force(w[:3], w[3:])).vector
    assert_allclose(part.read(w, np.eye(3)), expected, atol=1e-15)


def test_noise_has_its_standard_deviation_and_repeats_from_the_seed() -> None:
    """20000 samples: per-axis standard deviation within 2 % of the configured one, mean
    within 4 sigma / sqrt(N), and reset replays the same sequence."""
    part = sensor(tare="none", seed=7, noise_force={"value": 0.5, "unit": "N", "source": "t"},
                  noise_moment={"value": 0.02, "unit": "N*m", "source": "t"})
    samples = np.array([part.read(np.zeros(6), np.eye(3)).copy() for _ in range(20000)])
    std = np.array([0.5] * 3 + [0.02] * 3)
    assert_allclose(samples.std(axis=0), std, rtol=0.02)
    assert np.all(np.abs(samples.mean(axis=0)) < 4 * std / np.sqrt(20000))
    part.reset()
    assert_allclose(part.read(np.zeros(6), np.eye(3)), samples[0], rtol=0, atol=0)


def test_quantisation_rounds_to_the_nearest_quantum() -> None:
    """Forces to multiples of 0.05 N, moments of 0.002 N m."""
    part = sensor(tare="none", resolution_force={"value": 0.05, "unit": "N", "source": "t"},
                  resolution_moment={"value": 0.002, "unit": "N*m", "source": "t"})
    w = np.array([0.124, -0.026, 10.0, 0.0031, -0.0009, 0.0])
    assert_allclose(part.read(w, np.eye(3)), [0.1, -0.05, 10.0, 0.004, 0.0, 0.0], atol=1e-15)


@pytest.mark.parametrize(("entries", "message"), [
    ({"tare": "offset"}, "tare: expected one of"),
    ({"noise_force": {"value": -1.0, "unit": "N", "source": "t"}}, "noise_force: must be >= 0"),
    ({"resolution_moment": {"value": 0.01, "unit": "N", "source": "t"}},
     "resolution_moment.unit"),
    ({"seed": -2}, "seed: expected an integer"),
    ({"offset": 1}, "unknown key 'offset'"),
    ({"frame": ""}, "frame: expected a frame name")])
def test_bad_sensor_entries_are_refused_naming_the_field(entries: dict, message: str) -> None:
    """Each malformed entry is refused with its dotted field."""
    with pytest.raises(ConfigError, match=message):
        sensor(**entries)
