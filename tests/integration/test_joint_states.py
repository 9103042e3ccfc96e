"""/joint_states over real topics: a default-QoS subscriber (as RViz or robot_state_publisher)
receives every joint coordinate at the decimated rate."""

from __future__ import annotations

from pathlib import Path

from sensor_msgs.msg import JointState
from support import run_graph_from_params

from pkm_ros.core.experiment import load_experiment
from pkm_ros.core.plant.assembly import build_plant
from pkm_ros.core.robots import load_robot


def test_a_declared_viewer_gets_every_joint_at_100_hz_from_step_0(ros_domain: int,
                                                                  tmp_path: Path) -> None:
    """A 0.2 s planar run at 2 kHz whose plant waits for one /joint_states reader
    (`min_joint_states_subscribers`): a default-QoS viewer receives a message every 10 ms of
    sim time (every 20th step) from t = 0 to the last step, each naming every joint
    coordinate, passive ones included."""
    experiment = load_experiment("planar_p2p_pid")
    names = build_plant(load_robot(experiment.robot)).joint_coordinate_names
    received = run_graph_from_params(tmp_path, "planar_p2p_pid", 0.2,
                                     {"min_joint_states_subscribers": 1}, JointState,
                                     "/joint_states", 10)
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in received]
    assert stamps == list(range(0, 200_000_001, 10_000_000)), stamps
    assert all(tuple(m.name) == names and len(m.position) == len(m.velocity) == len(names)
               for m in received)
    assert {"d1", "theta2", "d3"} <= set(names)  # the planar stage's passive joints too
