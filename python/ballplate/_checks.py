"""Argument checks shared by the public functions: each error names the argument."""

from __future__ import annotations

import math
import numbers
import operator

import numpy as np

from . import _core

#: The step families, in the core's order of registration.
METHODS: tuple[str, ...] = tuple(_core.METHODS)

#: The families whose body curve has a corner at every junction of its pieces: the motion stops there.
CORNERED: tuple[str, ...] = tuple(_core.CORNERED)

#: The largest count any argument takes: the core counts in 64-bit integers.
MAX_COUNT = 2**63 - 1


def _show(value: object) -> str:
    """``repr(value)``, shortened: a huge integer or a long string would swamp the message."""
    if isinstance(value, numbers.Integral) and abs(int(value)) >= 10**30:
        return f"an integer of about {int(int(value).bit_length() * math.log10(2))} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def choice(value: object, name: str, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name}: must be a string, one of {choices}, not {type(value).__name__}")
    if value not in choices:
        raise ValueError(f"{name}: must be one of {choices}, not {_show(value)}")
    return value


def flag(value: object, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name}: must be True or False, not {type(value).__name__}")
    return bool(value)


def method(value: object) -> str:
    return choice(value, "method", METHODS)


def _scalar(value: object) -> object:
    """A 0-d array as the scalar it holds, as NumPy's own functions take it."""
    return value[()] if isinstance(value, np.ndarray) and value.ndim == 0 else value


def real(value: object, name: str) -> float:
    if type(value) is float:  # the common case, without the ABC checks
        number = value
    else:
        value = _scalar(value)
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
            raise TypeError(f"{name}: must be a real number, not {type(value).__name__}")
        try:
            number = float(value)
        except OverflowError:
            raise ValueError(f"{name}: must be finite, not {_show(value)}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name}: must be finite, not {number}")
    return number


def positive(value: object, name: str) -> float:
    number = real(value, name)
    if number <= 0.0:
        raise ValueError(f"{name}: must be > 0, not {number}")
    return number


def count(value: object, name: str, minimum: int = 1, maximum: int = MAX_COUNT) -> int:
    value = _scalar(value)
    expected = f"{name}: must be an integer from {minimum} to {maximum}"
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{expected}, not {value!r}")
    try:
        number = operator.index(value)  # type: ignore[arg-type]  # any object: TypeError below
    except TypeError:
        if isinstance(value, numbers.Number):
            raise ValueError(f"{expected}, not {_show(value)}") from None
        raise TypeError(f"{name}: must be an integer, not {type(value).__name__}") from None
    if not minimum <= number <= maximum:
        raise ValueError(f"{expected}, not {_show(number)}")
    return number


def float_array(value: object, name: str) -> np.ndarray:
    """``value`` as an aligned, C-contiguous, native-endian float64 array, as the core reads it: any
    array or nested sequence that NumPy converts to float64 (unaligned, byte-swapped, strided,
    read-only, 0-d); a copy only where one is needed. Complex values are refused, not truncated."""
    try:
        array = np.asarray(value)
        complex_ = (complex, np.complexfloating)
        if array.dtype.kind == "c" or (array.dtype == object and any(isinstance(x, complex_) for x in array.flat)):
            raise TypeError
        with np.errstate(over="ignore"):  # a longdouble beyond float64's range is inf, as in NumPy
            return np.require(array.astype(np.float64, copy=False), np.float64, ("C", "A"))
    except (TypeError, ValueError, OverflowError):
        raise TypeError(f"{name}: must be real numbers or an array of them") from None


def _plain_real(value: object) -> bool:
    return isinstance(value, (float, int)) and not isinstance(value, bool)


def finite_numbers(value: object, name: str, fields: tuple[str, ...]) -> tuple[float, ...]:
    """``value`` as ``len(fields)`` finite floats; the errors name the argument and its fields."""
    if isinstance(value, (tuple, list)) and len(value) == len(fields) and all(_plain_real(x) for x in value):
        return tuple(real(x, name) for x in value)  # the common case, without NumPy
    what = f"{len(fields)} numbers ({', '.join(fields)})"
    try:
        array = float_array(value, name)
    except TypeError:
        raise TypeError(f"{name}: must be {what}") from None
    if array.shape != (len(fields),):
        raise ValueError(f"{name}: must be {what}, got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name}: must be finite, got {array.tolist()}")
    return tuple(float(x) for x in array)


def point(value: object, name: str) -> tuple[float, float]:
    x, y = finite_numbers(value, name, ("x", "y"))
    return x, y


def fits(name: str, elements: int, bytes_each: int) -> None:
    """Raise MemoryError naming ``name`` and the size if ``elements`` values of ``bytes_each`` bytes
    would not fit in the memory available now (the core's check, before anything is allocated)."""
    _core.check_memory(name, min(elements * bytes_each, MAX_COUNT))
