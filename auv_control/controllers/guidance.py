"""Waypoint guidance blocks (placeholder, being written)."""

__all__: list[str] = []
