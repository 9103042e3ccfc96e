"""Pure-Python core: robots, plant, controllers, trajectories, metrics. Never imports rclpy."""
