"""Trim, linearisation and flight modes of the 9-DoF model."""
