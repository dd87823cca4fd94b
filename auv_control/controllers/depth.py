"""Depth autopilots for the 6-DOF REMUS (placeholder, being written)."""

__all__: list[str] = []
