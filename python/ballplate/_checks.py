"""Argument checks shared by the public functions: each error names the argument."""

from __future__ import annotations

import math
import numbers
import operator

import numpy as np

METHODS = ("circles", "viviani")


def choice(value: object, name: str, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name}: must be a string, one of {choices}, not {type(value).__name__}")
    if value not in choices:
        raise ValueError(f"{name}: must be one of {choices}, not {value!r}")
    return value


def method(value: object) -> str:
    return choice(value, "method", METHODS)


def real(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: must be a real number, not {type(value).__name__}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{name}: must be finite, not {number}")
    return number


def positive(value: object, name: str) -> float:
    number = real(value, name)
    if number <= 0.0:
        raise ValueError(f"{name}: must be > 0, not {number}")
    return number


def count(value: object, name: str, minimum: int = 1) -> int:
    if isinstance(value, bool):
        raise ValueError(f"{name}: must be an integer >= {minimum}, not {value!r}")
    try:
        number = operator.index(value)
    except TypeError:
        if isinstance(value, numbers.Number):
            raise ValueError(f"{name}: must be an integer >= {minimum}, not {value!r}") from None
        raise TypeError(f"{name}: must be an integer, not {type(value).__name__}") from None
    if number < minimum:
        raise ValueError(f"{name}: must be an integer >= {minimum}, not {number}")
    return number


def numbers(value: object, name: str, fields: tuple[str, ...]) -> tuple[float, ...]:
    """``value`` as ``len(fields)`` finite floats; the errors name the argument and its fields."""
    what = f"{len(fields)} numbers ({', '.join(fields)})"
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: must be {what}") from None
    if array.shape != (len(fields),):
        raise ValueError(f"{name}: must be {what}, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name}: must be finite, got {array.tolist()}")
    return tuple(float(x) for x in array)


def point(value: object, name: str) -> tuple[float, float]:
    return numbers(value, name, ("x", "y"))


def float_array(value: object, name: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: must be real numbers or an array of them") from None
