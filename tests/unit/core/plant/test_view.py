"""`Plant.mechanism_view`: the links, named frames and obstacles a viewer draws (what the
plant node publishes as markers), checked against Pinocchio's kinematics directly."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose
from support import moved_plant

from pkm_ros.core.plant.view import FLOATING_JOINTS

EXPERIMENTS = ["planar_p2p_pid", "stewart_sine_cascade", "veloce_p2p_pd",
               "arrow_pyramid_pidff_pass", "h4_ellipse_impedance"]


def _kinematics(plant) -> pin.Data:
    model = plant.chain.model
    data = model.createData()
    pin.forwardKinematics(model, data, plant.chain.q)
    pin.updateFramePlacements(model, data)
    return data


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_closure_is_drawn_closed_and_no_segment_is_a_point(name: str) -> None:
    """Each loop closure contributes two halves ending at points that coincide within the
    plant's loop-closure gap, and every segment is longer than a nanometre."""
    plant = moved_plant(name)
    view = plant.mechanism_view()
    assert view is not None
    lengths = np.linalg.norm(view.segments_m[:, 1] - view.segments_m[:, 0], axis=1)
    assert np.all(lengths > 1e-9)
    data = _kinematics(plant)
    for constraint in plant.chain.constraints:
        p1 = (data.oMi[constraint.joint1_id] * constraint.joint1_placement).translation
        p2 = (data.oMi[constraint.joint2_id] * constraint.joint2_placement).translation
        assert np.linalg.norm(p1 - p2) <= plant.max_loop_closure_gap_m + 1e-12
        assert any(np.array_equal(segment[1], p1) for segment in view.segments_m)


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_the_frames_and_links_are_pinocchios_placements(name: str) -> None:
    """Named frames sit at Pinocchio's frame placements; every joint that is not floating has
    the segment from its parent joint (when the two are apart), and no floating joint has one
    (a free flyer or 3-D translation is no physical link)."""
    plant = moved_plant(name)
    view = plant.mechanism_view()
    model, data = plant.chain.model, _kinematics(plant)
    frames = {f.name: data.oMf[i].translation for i, f in enumerate(model.frames)
              if f.type == pin.FrameType.OP_FRAME}
    assert view.frames_m.keys() == frames.keys()
    for frame, position in frames.items():
        assert_allclose(view.frames_m[frame], position, rtol=0, atol=1e-15)
    segments = {(tuple(a), tuple(b)) for a, b in view.segments_m}
    for j in range(1, model.njoints):
        pair = (tuple(data.oMi[model.parents[j]].translation), tuple(data.oMi[j].translation))
        apart = np.linalg.norm(np.subtract(*pair)) > 1e-9
        floating = model.joints[j].shortname() in FLOATING_JOINTS
        assert (pair in segments) == (apart and not floating), (name, model.names[j])


def test_the_workpiece_sphere_is_placed_by_its_body_frame() -> None:
    """H-4's workpiece (a sphere on the table) is drawn at the table frame's placement of its
    configured centre, with its configured radius; robots without obstacles have none."""
    plant = moved_plant("h4_ellipse_impedance")
    (sphere,) = plant.mechanism_view().spheres
    data = _kinematics(plant)
    table = plant.chain.model.getFrameId("table")
    assert_allclose(sphere.centre_m, data.oMf[table].act(np.array([0.0, 0.0, -0.027554])),
                    rtol=0, atol=1e-15)
    assert sphere.radius_m == 0.150 and sphere.name == "contact0"
    assert moved_plant("veloce_p2p_pd").mechanism_view().spheres == ()


def test_a_view_leaves_the_integrators_state_alone() -> None:
    """Computing a view changes neither the chain's state nor the next step's result."""
    a, b = moved_plant("veloce_p2p_pd"), moved_plant("veloce_p2p_pd")
    a.mechanism_view()
    for plant in (a, b):
        plant.step(np.full(plant.n_actuators, 0.5), 1e-4)
    assert np.array_equal(a.chain.q, b.chain.q) and np.array_equal(a.chain.v, b.chain.v)
