"""``pkm render BAG``: one instant of a recorded run drawn from its markers (the
/pkm/markers MarkerArrays the plant publishes, `pkm_ros.nodes.markers`) as a PNG, the view a
user gets in RViz or Foxglove, without ROS."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pkm_interfaces_py import topics
from pkm_ros.bags.reader import messages, open_reader
from pkm_ros.core.errors import ConfigError
from pkm_ros.core.plant.view import MechanismView, Sphere
from pkm_ros.nodes.markers import LINE_LIST, SPHERE, SPHERE_LIST

NS = 1_000_000_000


def view_from_markers(msg: Any) -> MechanismView:
    """The `MechanismView` a MarkerArray holds (the inverse of `serialize_markers`):
    LINE_LIST point pairs are the links, SPHERE_LIST points the named frames (named by
    index: the message has no names), SPHEREs the obstacles."""
    segments: list[np.ndarray] = []
    frames: dict[str, np.ndarray] = {}
    spheres: list[Sphere] = []
    for marker in msg.markers:
        points = np.array([[p.x, p.y, p.z] for p in marker.points], dtype=float).reshape(-1, 3)
        if marker.type == LINE_LIST:
            segments += list(points.reshape(-1, 2, 3))
        elif marker.type == SPHERE_LIST:
            frames.update((f"frame{len(frames)}", p) for p in points)
        elif marker.type == SPHERE:
            position = marker.pose.position
            spheres.append(Sphere(f"obstacle{len(spheres)}",
                                  np.array([position.x, position.y, position.z]),
                                  0.5 * marker.scale.x))
    return MechanismView(np.array(segments, dtype=float).reshape(-1, 2, 3), frames,
                         tuple(spheres))


def markers_at(bag: Path, at_s: float | None) -> tuple[int, MechanismView]:
    """The last MarkerArray of ``bag`` stamped at or before ``at_s`` [s] (None: the last
    one), as (stamp [ns], view).

    Raises:
        ConfigError: ``at_s`` is negative or not finite, or the bag has no markers.
        BagError: The bag cannot be read.
    """
    if at_s is not None and not (np.isfinite(at_s) and at_s >= 0.0):
        raise ConfigError(f"--at: expected a sim time >= 0 s, got {at_s}")
    from rosbags.typesys import Stores, get_typestore

    reader = open_reader(bag)
    try:
        connections = [c for c in reader.connections if c.topic == topics.MARKERS]
        if not connections:
            raise ConfigError(f"{bag}: no {topics.MARKERS} in the bag (recorded before the "
                              "markers existed, or with markers_rate_hz 0)")
        chosen: tuple[int, bytes] | None = None
        first: tuple[int, bytes] | None = None
        for _, t_ns, raw in messages(reader, connections):
            first = first or (t_ns, raw)
            if at_s is None or t_ns <= round(at_s * NS):
                chosen = (t_ns, raw)
        if first is None:
            raise ConfigError(f"{bag}: {topics.MARKERS} has no message")
        if chosen is None:
            raise ConfigError(f"--at: {at_s:g} s is before the first markers "
                              f"({first[0] / NS:g} s)")
        typestore = get_typestore(Stores.ROS2_JAZZY)
        msg = typestore.deserialize_cdr(chosen[1], connections[0].msgtype)
    finally:
        reader.close()
    return chosen[0], view_from_markers(msg)


def render(bag: Path, at_s: float | None, out: Path) -> int:
    """Draw the bag's markers at ``at_s`` into ``out`` (checked by the caller); exit status."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pkm_ros.core.plots import save_figure

    t_ns, view = markers_at(bag, at_s)
    fig = plt.figure(figsize=(6.0, 5.5))
    ax = fig.add_subplot(projection="3d")
    for start, end in view.segments_m:
        ax.plot(*np.stack([start, end]).T, color="#333340", lw=2.0)
    if view.frames_m:
        ax.scatter(*np.array(list(view.frames_m.values())).T, color="#e6731a", s=30)
    for sphere in view.spheres:
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
        x, y, z = (sphere.centre_m[:, None, None] + sphere.radius_m * np.stack(
            [np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)]))
        ax.plot_wireframe(x, y, z, color="#4d8ce6", alpha=0.25, lw=0.5)
    points = view.segments_m.reshape(-1, 3)
    ax.set_box_aspect(tuple(np.maximum(np.ptp(points, axis=0), 1e-3)) if len(points) else None)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    save_figure(fig, out, f"{bag.name}: t = {t_ns / NS:.4f} s (world frame)")
    print(f"{out}: {len(view.segments_m)} links, {len(view.frames_m)} frames, "
          f"{len(view.spheres)} obstacles at t = {t_ns / NS:.6f} s")
    return 0
