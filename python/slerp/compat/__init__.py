"""Compatibility layers that reproduce other libraries' semantics exactly."""
