"""The mechanism as a visualization_msgs/MarkerArray for RViz and Foxglove (no URDF: a closed
chain does not fit one), serialized once per published instant (no ROS import: the render
tool reads the same layout back).

Markers, all in frame ``world``, namespace ``pkm``: id 0 the links (LINE_LIST, one pair of
points per segment), id 1 the named frames (SPHERE_LIST: platform, tool, table), ids 2... the
obstacles (one SPHERE each, translucent). Their ids and count stay the same all run, so a
viewer replaces each marker in place.
"""

from __future__ import annotations

import numpy as np

from pkm_interfaces_py.cdr import MarkerSpec, marker_array
from pkm_ros.core.plant.view import MechanismView

MARKERS_RATE_HZ = 30.0  # [Hz] of sim time, the default of the plant and recorder parameter
FRAME_ID = "world"
NAMESPACE = "pkm"
LINK_WIDTH_M = 0.004  # [m] line width of the links
FRAME_DIAMETER_M = 0.012  # [m] ball of a named frame
LINKS, FRAMES, FIRST_OBSTACLE = 0, 1, 2
LINE_LIST, SPHERE_LIST, SPHERE = 5, 7, 2  # visualization_msgs/Marker types
_LINK_RGBA = (0.2, 0.2, 0.25, 1.0)
_FRAME_RGBA = (0.9, 0.45, 0.1, 1.0)
_OBSTACLE_RGBA = (0.3, 0.55, 0.9, 0.35)
_ORIGIN = (0.0, 0.0, 0.0)
_NO_POINTS = np.zeros((0, 3))


def marker_specs(view: MechanismView) -> list[MarkerSpec]:
    """The markers of one `MechanismView`."""
    frames = np.array(list(view.frames_m.values()), dtype=float).reshape(-1, 3)
    markers = [
        MarkerSpec(NAMESPACE, LINKS, LINE_LIST, _ORIGIN, (LINK_WIDTH_M, 0.0, 0.0), _LINK_RGBA,
                   view.segments_m.reshape(-1, 3)),
        MarkerSpec(NAMESPACE, FRAMES, SPHERE_LIST, _ORIGIN, (FRAME_DIAMETER_M,) * 3,
                   _FRAME_RGBA, frames)]
    markers += [MarkerSpec(NAMESPACE, FIRST_OBSTACLE + i, SPHERE,
                           tuple(float(x) for x in sphere.centre_m),  # type: ignore[arg-type]
                           (2.0 * sphere.radius_m,) * 3, _OBSTACLE_RGBA, _NO_POINTS)
                for i, sphere in enumerate(view.spheres)]
    return markers


def serialize_markers(t_ns: int, view: MechanismView) -> bytes:
    """One MarkerArray of ``view`` at sim time ``t_ns`` [ns], as CDR bytes."""
    return marker_array(t_ns, FRAME_ID, marker_specs(view))
