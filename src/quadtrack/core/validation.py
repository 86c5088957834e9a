"""Checks of what the Python doors are handed (``Controller``, ``Plant``, ``Reference``, ``simulate``,
``Run.save``, the environments, a user controller's returns): real numbers of the right shape, finite
where the kernel needs them, or an exception that names the argument and what it takes.

A wrong type (complex, strings, booleans, objects) is a ``TypeError``; a wrong shape, a non-finite
value or a value out of its range a ``ValueError``; every message is one line. The compiled kernel
checks nothing of this itself: these run once per call from Python, outside its loops. A float64
array of the right shape takes the fast path (attribute checks and one compiled scan for NaN and
infinity), so ``Controller.step`` stays within 1.2 x of its unchecked cost
(``benchmarks/controller_step.py``).
"""

import math
import os
import re
from numbers import Integral, Real

import numpy as np

from .jit import cached_jit, jit

REAL_KINDS = "fiu"
"""NumPy dtype kinds taken as real numbers: floats and integers (not booleans, complex or objects)."""

NONFINITE_INPUT = -1
"""What a compiled entry point returns, in place of a status, when it refused an input array holding
NaN or infinity before touching any state (``refuse_nonfinite`` then names it)."""

_F64 = np.dtype(np.float64)


@jit
def first_nonfinite(a) -> int:
    """The flat index of the first NaN or infinity of ``a``, or -1 when every value is finite."""
    i = 0
    for x in a.flat:
        if not math.isfinite(x):
            return i
        i += 1
    return -1


nonfinite_at = cached_jit(getattr(first_nonfinite, "py_func", first_nonfinite))
"""``first_nonfinite`` compiled for Python callers (cached, not inlined); the same function with
``NUMBA_DISABLE_JIT=1``, where the decorators return it as it is."""


def real_array(name: str, a, shape: tuple) -> np.ndarray:
    """``a`` as a float64 array of ``shape`` (an entry None takes any length), values unchecked.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    a : array_like
        What was given.
    shape : tuple of int or None
        The shape expected.

    Returns
    -------
    numpy.ndarray
        ``a`` itself when it is already a float64 array, else a float64 copy.

    Raises
    ------
    TypeError
        When ``a`` is not an array of real numbers.
    ValueError
        When its shape is not ``shape``.
    """
    if type(a) is np.ndarray and a.dtype == _F64 and a.shape == shape:  # arrays numba made have their own dtype object
        return a
    if type(a) is not np.ndarray or a.dtype != _F64:
        try:
            given = np.asarray(a)
        except (ValueError, TypeError):  # ragged nested sequences
            raise TypeError(
                f"{name} must be an array of real numbers of shape {_shape(shape)}, got a ragged sequence"
            ) from None
        if given.dtype.kind not in REAL_KINDS:
            raise TypeError(f"{name} must be real numbers, got an array of {given.dtype}")
        a = given.astype(np.float64)
    if len(a.shape) != len(shape) or any(n is not None and m != n for m, n in zip(a.shape, shape)):
        raise ValueError(f"{name} must have shape {_shape(shape)}, got {a.shape}")
    return a


def finite_array(name: str, a, shape: tuple) -> np.ndarray:
    """``real_array`` whose every value is finite (no NaN or infinity), else ValueError naming ``name``
    and the first offending value."""
    a = real_array(name, a, shape)
    bad = nonfinite_at(a)
    if bad >= 0:
        raise ValueError(f"{name} must be finite, got {a.flat[bad]} at flat index {bad}")
    return a


def refuse_nonfinite(**arrays) -> None:
    """Raise ``finite_array``'s ValueError for the first of ``arrays`` (name=array) that holds NaN or
    infinity: what a caller does when a compiled entry point returned ``NONFINITE_INPUT``."""
    for name, a in arrays.items():
        finite_array(name, a, a.shape)


def finite_number(name: str, x) -> float:
    """``x`` as a finite float.

    Raises
    ------
    TypeError
        When ``x`` is not a real number (a bool, a complex, a string, an array of more than one value).
    ValueError
        When it is NaN or infinite.
    """
    if type(x) is float and math.isfinite(x):
        return x
    if isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in REAL_KINDS:
        x = x.item()
    if isinstance(x, bool | np.bool_) or not isinstance(x, Real):
        raise TypeError(f"{name} must be a real number, got {_short(x)} ({type(x).__name__})")
    value = float(x)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def whole_number(name: str, x, minimum: int, maximum: int) -> int:
    """``x`` as an int in [``minimum``, ``maximum``]: a Python or NumPy integer, not a float, string or bool.

    Raises
    ------
    TypeError
        When ``x`` is not an integer.
    ValueError
        When it is outside the range.
    """
    allowed = f"{minimum} <= {name} <= {maximum:,}"
    if isinstance(x, bool | np.bool_) or not isinstance(x, Integral):
        raise TypeError(f"{name} must be a whole number (int), got {_short(x)} ({type(x).__name__}); allowed {allowed}")
    value = int(x)
    if not minimum <= value <= maximum:
        raise ValueError(f"{name} out of range, got {value}; allowed {allowed}")
    return value


def status_code(name: str, code, names) -> int:
    """``code`` as an int index of ``names`` (a status of ``layout.STATUS_NAMES``), else TypeError or
    ValueError naming ``name`` and the codes allowed."""
    if type(code) is int and 0 <= code < len(names):
        return code
    allowed = ", ".join(f"{i} ({n})" for i, n in enumerate(names))
    if isinstance(code, bool | np.bool_) or not isinstance(code, Integral):
        given = f"{_short(code)} ({type(code).__name__})"
        raise TypeError(f"{name} must be a status code (int), got {given}; allowed {allowed}")
    value = int(code)
    if not 0 <= value < len(names):
        raise ValueError(f"{name} must be a known status code, got {value}; allowed {allowed}")
    return value


PLAIN_NAME = re.compile(r"[^./\\\x00-\x1f][^/\\\x00-\x1f]{0,127}")
"""A name that may become a file or folder name: no separator or control character, not hidden, not
``.`` or ``..``, at most 128 characters."""


def plain_name(text: str, name: str = "") -> str:
    """``text`` when it matches ``PLAIN_NAME``, else ValueError (naming ``name`` when given) saying why
    such a name would choose where files go."""
    if not isinstance(text, str) or PLAIN_NAME.fullmatch(text) is None:
        raise ValueError(
            f"{name + ': ' if name else ''}{_short(text)} would choose where files go; it must be a plain file name "
            "(no '/', '\\' or control character, not starting with '.', at most 128 characters)"
        )
    return text


def flag(name: str, x) -> bool:
    """``x`` when it is a bool (Python's or NumPy's), else TypeError naming ``name``."""
    if not isinstance(x, bool | np.bool_):
        raise TypeError(f"{name} must be True or False, got {_short(x)} ({type(x).__name__})")
    return bool(x)


def path_like(name: str, x):
    """``x`` when it is a str or an ``os.PathLike``, else TypeError naming ``name``."""
    if not isinstance(x, str | os.PathLike):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {_short(x)} ({type(x).__name__})")
    return x


def controller_object(name: str, c):
    """``c`` when it has callable ``reset`` and ``step`` (the contract of ``simulation/stepped.py``), else
    TypeError naming ``name`` and what it lacks."""
    missing = [m for m in ("reset", "step") if not callable(getattr(c, m, None))]
    if missing:
        raise TypeError(
            f"{name} must have methods reset(measurement, t) and step(t, measurement, reference); "
            f"{type(c).__name__} lacks {' and '.join(missing)}"
        )
    return c


def _short(x) -> str:
    """``repr(x)`` on one line, cut to 60 characters."""
    text = " ".join(repr(x).split())
    return text if len(text) <= 60 else text[:57] + "..."


def _shape(shape: tuple) -> str:
    """A shape for a message, None shown as n: (n, 4)."""
    return "(" + ", ".join("n" if n is None else str(n) for n in shape) + ("," if len(shape) == 1 else "") + ")"
