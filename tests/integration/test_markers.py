"""/pkm/markers: the mechanism as a MarkerArray a viewer (RViz, Foxglove) receives over real
topics, and whose bytes an independent CDR reader turns back into the plant's view."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.testing import assert_array_equal
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosbags.typesys import Stores, get_typestore
from support import moved_plant, run_graph_from_params
from visualization_msgs.msg import MarkerArray

from pkm_interfaces_py import topics
from pkm_interfaces_py.cdr import stamp_ns
from pkm_ros.nodes.markers import FIRST_OBSTACLE, FRAMES, LINKS, serialize_markers
from pkm_ros.tools.render import view_from_markers


def test_the_markers_bytes_hold_the_view_exactly() -> None:
    """H-4 with its workpiece: rosbags' and rclpy's CDR readers (two independent ones) turn
    the serializer's bytes back into the same links, frames and obstacle (exact floats), ids
    0, 1, 2 in frame world; the stamp sits where the recorder reads it (byte 8); the bytes
    are padded to 4 as DDS delivers them and are the same every time (rclpy's own serializer
    leaves alignment gaps uninitialized: two runs recorded different bytes)."""
    view = moved_plant("h4_ellipse_impedance", steps=0).mechanism_view()
    data = serialize_markers(1_234_567_891, view)
    assert stamp_ns(data, 8) == 1_234_567_891
    assert len(data) % 4 == 0 and serialize_markers(1_234_567_891, view) == data
    by_rclpy = deserialize_message(data, MarkerArray)
    assert [(m.id, m.type, m.header.frame_id, len(m.points)) for m in by_rclpy.markers] == \
        [(LINKS, 5, "world", 2 * len(view.segments_m)), (FRAMES, 7, "world", 2),
         (FIRST_OBSTACLE, 2, "world", 0)]
    assert by_rclpy.markers[FIRST_OBSTACLE].scale.x == 2 * view.spheres[0].radius_m
    assert by_rclpy.markers[FIRST_OBSTACLE].pose.orientation.w == 1.0
    last = by_rclpy.markers[LINKS].points[-1]
    assert (last.x, last.y, last.z) == tuple(view.segments_m[-1, 1])
    msg = get_typestore(Stores.ROS2_JAZZY).deserialize_cdr(
        data, "visualization_msgs/msg/MarkerArray")
    assert [m.id for m in msg.markers] == [LINKS, FRAMES, FIRST_OBSTACLE]
    assert {m.header.frame_id for m in msg.markers} == {"world"}
    back = view_from_markers(msg)
    assert_array_equal(back.segments_m, view.segments_m)
    assert_array_equal(np.array(list(back.frames_m.values())),
                       np.array(list(view.frames_m.values())))
    assert_array_equal(back.spheres[0].centre_m, view.spheres[0].centre_m)
    assert back.spheres[0].radius_m == view.spheres[0].radius_m


def test_a_viewer_gets_the_mechanism_at_the_markers_rate(ros_domain: int,
                                                         tmp_path: Path) -> None:
    """A 0.2 s planar run at 2 kHz with `markers_rate_hz` 100 whose plant waits for one
    markers reader (`min_markers_subscribers`): a viewer subscribing as RViz does with
    Transient Local durability receives a MarkerArray every 10 ms of sim time from t = 0 to
    the last step, each with the plant's links and named frames (without the wait, a loaded
    machine ended the run before the viewer matched: it got none)."""
    n_links = len(moved_plant("planar_p2p_pid", steps=0).mechanism_view().segments_m)
    received = run_graph_from_params(
        tmp_path, "planar_p2p_pid", 0.2, {"markers_rate_hz": 100.0, "min_markers_subscribers": 1},
        MarkerArray, topics.MARKERS, QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                                                durability=DurabilityPolicy.TRANSIENT_LOCAL))
    stamps = [m.markers[0].header.stamp.sec * 10**9 + m.markers[0].header.stamp.nanosec
              for m in received]
    assert stamps == list(range(0, 200_000_001, 10_000_000)), stamps
    assert all(len(m.markers) == 2 and len(m.markers[LINKS].points) == 2 * n_links and
               len(m.markers[FRAMES].points) == 1 for m in received)
