"""Metric sets: one module per kind of experiment, each with ``compute``."""
