"""Ocean currents (placeholder, being written)."""

__all__: list[str] = []
