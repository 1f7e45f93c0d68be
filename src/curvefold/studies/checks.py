"""Argument checks shared by the studies: a bad value is a ValueError naming the argument and its unit."""

from __future__ import annotations

import math
import numbers

__all__ = ["positive"]


def positive(value: object, name: str, unit: str) -> float:
    """`value` as a float when it is a positive finite real number (not a bool), else a ValueError
    naming `name` and its `unit`."""
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not (math.isfinite(value) and value > 0)
    ):
        raise ValueError(f"{name} must be a positive finite number [{unit}], got {value!r}")
    return float(value)
