"""Parafoil-payload physics and emulated hardware; no rclpy outside nodes/."""
