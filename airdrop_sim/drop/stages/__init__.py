"""The closed loop cut into the stages the node graph runs, one per node.

Each stage is plain Python (no rclpy): it holds its own state and advances on a tick
with what it received before that tick.  ``airdrop_sim.drop.pipeline`` runs them in one
process; the nodes of ``airdrop_gnc.nodes`` run the same stages over DDS, so the two
give the same drop.
"""
