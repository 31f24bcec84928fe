"""Navigation, guidance and control for the airdrop system; no rclpy outside nodes/."""
