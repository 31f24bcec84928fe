"""Thin rclpy nodes of the graph: each wraps one stage of the closed loop."""
