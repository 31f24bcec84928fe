"""ROS 2 nodes of the simulation side (thin rclpy wrappers around airdrop_sim)."""
