"""Command-line tools that run the node graph."""
