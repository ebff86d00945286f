"""Errors raised for bad instance input.

Every message names where the problem is (file, line, field or trip) and
what was expected. The CLI maps :class:`InstanceError` to exit status 2.
"""

__all__ = ["InstanceError"]


class InstanceError(ValueError):
    """Malformed or inconsistent instance data."""
