"""Controller gains as ROS parameters: changed at run time, validated by the scheme."""

from __future__ import annotations

import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter

from pkm_ros.core.config import resolve
from pkm_ros.nodes.controller_node import ControllerNode

EXPERIMENT = str(resolve("experiments", "planar_p2p_computed_torque"))


def test_valid_gain_change_is_applied_and_invalid_one_refused(ros_domain: int) -> None:
    """A new wn is applied; a Ki above Kd Kp is refused with the scheme's reason."""
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        node = ControllerNode("computed_torque", context=context,
                              parameter_overrides=[Parameter("experiment", value=EXPERIMENT)])
        result = node.set_parameters([Parameter("natural_frequency_rad_s", value=300.0)])[0]
        assert result.successful
        assert node.controller.config.natural_frequency_rad_s == 300.0
        result = node.set_parameters([Parameter("ki", value=1.0e9)])[0]
        assert not result.successful
        assert "K_i < K_d K_p" in result.reason
        assert node.controller.config.ki != 1.0e9
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)


def test_gains_given_as_parameters_override_the_experiment(ros_domain: int) -> None:
    """A damping_ratio parameter at start replaces the experiment's value."""
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        node = ControllerNode("computed_torque", context=context, parameter_overrides=[
            Parameter("experiment", value=EXPERIMENT), Parameter("damping_ratio", value=0.7)])
        assert node.controller.config.damping_ratio == 0.7
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
