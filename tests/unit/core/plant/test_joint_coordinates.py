"""`Plant.joint_coordinates`: every joint coordinate of the chain, active and passive, by name
(what the plant node publishes on /joint_states)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose
from support import moved_plant

EXPERIMENTS = ["planar_p2p_pid", "stewart_sine_cascade", "veloce_p2p_pd",
               "arrow_pyramid_pidff_pass", "h4_sphere_circle_id"]


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_one_name_and_value_per_velocity_coordinate(name: str) -> None:
    """As many names, positions and velocities as the chain has velocity coordinates; the
    names are unique and start with the model's joint names."""
    plant = moved_plant(name)
    model = plant.chain.model
    names = plant.joint_coordinate_names
    position, velocity = plant.joint_coordinates()
    assert len(names) == len(set(names)) == model.nv == position.size == velocity.size
    assert {n.split("/")[0] for n in names} == set(list(model.names)[1:])
    assert np.all(np.isfinite(position)) and np.all(np.isfinite(velocity))


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_one_dof_coordinates_are_the_joint_values(name: str) -> None:
    """For revolute and prismatic joints the position is the joint's own q and the velocity
    its v, read back through the model's own indices."""
    plant = moved_plant(name)
    model, q, v = plant.chain.model, plant.chain.q, plant.chain.v
    position, velocity = plant.joint_coordinates()
    for joint in model.joints[1:]:
        if joint.nq == joint.nv == 1:
            assert_allclose(position[joint.idx_v], q[joint.idx_q], rtol=0, atol=1e-15)
            assert_allclose(velocity[joint.idx_v], v[joint.idx_v], rtol=0, atol=0)


def test_the_free_flyer_position_integrates_back_to_its_configuration() -> None:
    """Stewart's platform (a free flyer): integrating the published coordinates from the
    neutral configuration gives the chain's configuration back (SE(3) log and exp agree)."""
    plant = moved_plant("stewart_sine_cascade")
    model = plant.chain.model
    position, _ = plant.joint_coordinates()
    assert_allclose(pin.integrate(model, pin.neutral(model), position), plant.chain.q,
                    rtol=0, atol=1e-12)
