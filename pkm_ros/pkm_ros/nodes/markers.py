"""The mechanism as a visualization_msgs/MarkerArray for RViz and Foxglove (no URDF: a closed
chain does not fit one), serialized once per published instant.

Markers, all in frame ``world``, namespace ``pkm``: id 0 the links (LINE_LIST, one pair of
points per segment), id 1 the named frames (SPHERE_LIST: platform, tool, table), ids 2... the
obstacles (one SPHERE each, translucent). Their ids and count stay the same all run, so a
viewer replaces each marker in place.
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point
from rclpy.serialization import serialize_message
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from pkm_ros.core.plant.view import MechanismView

MARKERS_RATE_HZ = 30.0  # [Hz] of sim time, the default of the plant and recorder parameter
FRAME_ID = "world"
NAMESPACE = "pkm"
LINK_WIDTH_M = 0.004  # [m] line width of the links
FRAME_DIAMETER_M = 0.012  # [m] ball of a named frame
LINKS, FRAMES, FIRST_OBSTACLE = 0, 1, 2
_LINK_COLOUR = ColorRGBA(r=0.2, g=0.2, b=0.25, a=1.0)
_FRAME_COLOUR = ColorRGBA(r=0.9, g=0.45, b=0.1, a=1.0)
_OBSTACLE_COLOUR = ColorRGBA(r=0.3, g=0.55, b=0.9, a=0.35)


def _point(xyz: object) -> Point:
    x, y, z = (float(v) for v in xyz)  # type: ignore[attr-defined]
    return Point(x=x, y=y, z=z)


class MarkerArraySerializer:
    """Turns `MechanismView`s into MarkerArray CDR bytes stamped with sim time."""

    def __init__(self) -> None:
        self._message = MarkerArray()

    @staticmethod
    def _marker(marker_id: int, kind: int, colour: ColorRGBA, stamp: Time) -> Marker:
        marker = Marker(ns=NAMESPACE, id=marker_id, type=kind, action=Marker.ADD,
                        color=colour, frame_locked=False)
        marker.header.frame_id = FRAME_ID
        marker.header.stamp = stamp
        marker.pose.orientation.w = 1.0
        return marker

    def serialize(self, t_ns: int, view: MechanismView) -> bytes:
        """One MarkerArray of ``view`` at sim time ``t_ns`` [ns], as CDR bytes."""
        sec, nanosec = divmod(t_ns, 1_000_000_000)
        stamp = Time(sec=sec, nanosec=nanosec)
        links = self._marker(LINKS, Marker.LINE_LIST, _LINK_COLOUR, stamp)
        links.scale.x = LINK_WIDTH_M
        links.points = [_point(p) for segment in view.segments_m for p in segment]
        frames = self._marker(FRAMES, Marker.SPHERE_LIST, _FRAME_COLOUR, stamp)
        frames.scale.x = frames.scale.y = frames.scale.z = FRAME_DIAMETER_M
        frames.points = [_point(p) for p in view.frames_m.values()]
        markers = [links, frames]
        for i, sphere in enumerate(view.spheres):
            ball = self._marker(FIRST_OBSTACLE + i, Marker.SPHERE, _OBSTACLE_COLOUR, stamp)
            ball.pose.position = _point(sphere.centre_m)
            ball.scale.x = ball.scale.y = ball.scale.z = 2.0 * sphere.radius_m
            markers.append(ball)
        self._message.markers = markers
        return serialize_message(self._message)
