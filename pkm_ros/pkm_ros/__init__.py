"""pkm: lockstep ROS 2 control graph for parallel kinematic manipulators.

`pkm_ros.core` is pure Python (no rclpy); `pkm_ros.nodes` holds the thin rclpy adapters.
"""

__version__ = "0.1.0"
