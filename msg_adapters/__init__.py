"""Conversions between numpy state and ROS messages: the only place that knows both."""
