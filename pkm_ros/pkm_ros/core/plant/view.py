"""What a viewer draws of a closed chain: its links as segments, its named frames and its
obstacles, in the world frame, from the exact state (no URDF: a closed chain does not fit one).

The links are the spanning tree's joint-to-joint segments (a floating joint, free flyer or
3-D translation, has no physical link to its parent and is left out), each loop closure's
two halves (from each side's joint to the closure point) and the segment from each named
frame's joint to the frame. Zero-length segments (joints at one point, e.g. a universal
joint as two revolutes) are dropped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

FLOATING_JOINTS = ("JointModelFreeFlyer", "JointModelTranslation")
_MIN_SEGMENT_M = 1e-9  # [m] shorter segments are joints at one point, not links


@dataclass(frozen=True)
class Sphere:
    """An obstacle a viewer draws as a ball.

    Attributes:
        name: Which obstacle (``contact<i>``).
        centre_m: Centre in the world frame [m].
        radius_m: Radius [m].
    """

    name: str
    centre_m: np.ndarray
    radius_m: float


@dataclass(frozen=True)
class MechanismView:
    """One instant of the mechanism, world frame.

    Attributes:
        segments_m: (n, 2, 3) link segments, start and end points [m].
        frames_m: Named operational frames (platform, tool, table) -> position [m].
        spheres: Obstacles (the environment's sphere contacts).
    """

    segments_m: np.ndarray
    frames_m: dict[str, np.ndarray]
    spheres: tuple[Sphere, ...]


@dataclass(frozen=True)
class SphereObstacle:
    """Where an obstacle sits: a point of a body frame and its radius (plant configuration)."""

    frame_id: int
    centre_m: np.ndarray  # [m] in the body frame
    radius_m: float


class MechanismViewer:
    """Computes `MechanismView`s of one model, with its own kinematics buffer (the
    integrator's data stay untouched)."""

    def __init__(self, model: pin.Model, constraints: Sequence[pin.RigidConstraintModel],
                 obstacles: Sequence[SphereObstacle] = ()) -> None:
        self.model = model
        self.data = model.createData()
        self._tree = [(model.parents[j], j) for j in range(1, model.njoints)
                      if model.joints[j].shortname() not in FLOATING_JOINTS]
        self._closures = [(c.joint1_id, c.joint1_placement, c.joint2_id, c.joint2_placement)
                          for c in constraints]
        self._frames = [(f.name, i, f.parentJoint) for i, f in enumerate(model.frames)
                        if f.type == pin.FrameType.OP_FRAME]
        self._obstacles = tuple(obstacles)

    def view(self, q: np.ndarray) -> MechanismView:
        """The mechanism at configuration ``q``."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        origins = [data.oMi[j].translation.copy() for j in range(model.njoints)]
        pairs = [(origins[parent], origins[child]) for parent, child in self._tree]
        for joint1, placement1, joint2, placement2 in self._closures:
            pairs.append((origins[joint1], (data.oMi[joint1] * placement1).translation.copy()))
            pairs.append((origins[joint2], (data.oMi[joint2] * placement2).translation.copy()))
        frames = {name: data.oMf[i].translation.copy() for name, i, _ in self._frames}
        pairs += [(origins[joint], frames[name]) for name, _, joint in self._frames]
        kept = [(a, b) for a, b in pairs if np.linalg.norm(b - a) > _MIN_SEGMENT_M]
        segments = np.array(kept, dtype=float).reshape(-1, 2, 3)
        spheres = tuple(
            Sphere(f"contact{i}", data.oMf[o.frame_id].act(o.centre_m), o.radius_m)
            for i, o in enumerate(self._obstacles))
        return MechanismView(segments, frames, spheres)
