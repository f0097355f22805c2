"""Bringing the soccer graph up: its description, launcher, demo, benchmarks; drawing bags."""
