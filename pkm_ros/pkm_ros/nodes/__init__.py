"""rclpy adapters: parameters in, core objects built once, callbacks that convert and publish."""
