"""Control: heading/turn-rate control, allocation to the steering lines, master controller (no rclpy)."""
