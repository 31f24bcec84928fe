"""The node graph's contract, free of rclpy: topic table and the lockstep handshake."""
