"""Argument checks with one-line errors that name the field, the value and what is allowed.

Every public constructor and every recipe config validates its inputs with these helpers
before any torch work, so a typo ends in ``num_envs=0 is not allowed: expected an integer >= 1``
(an :class:`InvalidValueError`, which is a ``ValueError``) instead of a traceback from inside torch. Integers may be Python or NumPy
integers (``numpy.int64`` from an array is as good as ``int``); ``bool`` is never an integer
here (``num_envs=True`` is a mistake, not ``1``).

Examples:
    >>> check_int("num_envs", 4, minimum=1)
    4
    >>> check_int("num_envs", 0, minimum=1)
    Traceback (most recent call last):
    ...
    pamc_torchrl.validation.InvalidValueError: num_envs=0 is not allowed: expected an integer >= 1
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np
import torch

__all__ = [
    "InputError", "InvalidValueError", "InvalidTypeError", "MAX_SEED",
    "check_int", "check_float", "check_positive", "check_bool", "check_optional_bool", "check_seed", "check_device", "check_choice",
]

class InputError(Exception):
    """Marks an error about what a user passed (an argument, a config value, a file), not a bug.

    The recipes print these as one line without a traceback
    (:func:`~pamc_torchrl.training.cli.hydra_recipe`); catch the built-in types as usual
    (:class:`InvalidValueError` is a ``ValueError``, :class:`InvalidTypeError` a ``TypeError``).
    """


class InvalidValueError(InputError, ValueError):
    """A value of the right type outside what is allowed."""


class InvalidTypeError(InputError, TypeError):
    """A value of the wrong type."""


MAX_SEED = 2**64 - 1
"""Largest seed a ``torch.Generator`` takes (an unsigned 64-bit integer)."""


def _is_int(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _bounds(minimum: int | float | None, maximum: int | float | None) -> str:
    if minimum is not None and maximum is not None:
        return f" in [{minimum}, {maximum}]"
    if minimum is not None:
        return f" >= {minimum}"
    if maximum is not None:
        return f" <= {maximum}"
    return ""


def check_int(name: str, value: Any, *, minimum: int | None = None, maximum: int | None = None,
              hint: str = "") -> int:
    """``value`` as a Python ``int`` when it is an integer within ``[minimum, maximum]``.

    Args:
        name: the field, for the message.
        value: an ``int`` or NumPy integer (not ``bool``, not a float, not a string).
        minimum, maximum: inclusive bounds (``None``: unbounded).
        hint: appended to the message (why the bound exists).

    Raises:
        TypeError: ``value`` is not an integer.
        ValueError: it is out of range.
    """
    expected = f"an integer{_bounds(minimum, maximum)}"
    suffix = f" ({hint})" if hint else ""
    if not _is_int(value):
        raise InvalidTypeError(f"{name}={value!r} is not allowed: expected {expected}, got {type(value).__name__}{suffix}")
    value = int(value)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise InvalidValueError(f"{name}={value!r} is not allowed: expected {expected}{suffix}")
    return value


def check_float(name: str, value: Any, *, minimum: float | None = None, maximum: float | None = None) -> float:
    """``value`` as a ``float`` when it is a real number within ``[minimum, maximum]``.

    Raises:
        TypeError: ``value`` is not a real number (``bool`` and strings are not).
        ValueError: it is out of range or not finite.
    """
    expected = f"a number{_bounds(minimum, maximum)}"
    if not isinstance(value, numbers.Real) or isinstance(value, bool):
        raise InvalidTypeError(f"{name}={value!r} is not allowed: expected {expected}, got {type(value).__name__}")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")) \
            or (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise InvalidValueError(f"{name}={value!r} is not allowed: expected {expected}")
    return value


def check_positive(name: str, value: Any) -> float:
    """``value`` as a ``float`` when it is a finite number ``> 0``.

    Raises:
        TypeError: not a real number.
        ValueError: ``<= 0`` or not finite.
    """
    value = check_float(name, value)
    if value <= 0:
        raise InvalidValueError(f"{name}={value!r} is not allowed: expected a number > 0")
    return value


def check_bool(name: str, value: Any) -> bool:
    """``value`` when it is ``True`` or ``False`` (Python or NumPy); see :func:`check_optional_bool`."""
    if value is None:
        raise InvalidTypeError(f"{name}=None is not allowed: expected True or False")
    return check_optional_bool(name, value)


def check_optional_bool(name: str, value: Any) -> bool | None:
    """``value`` when it is ``True``, ``False`` (Python or NumPy) or ``None``.

    Strings such as ``"no"`` are refused: ``bool("no")`` is ``True``, the opposite of what was meant.

    Raises:
        TypeError: any other value.
    """
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise InvalidTypeError(f"{name}={value!r} is not allowed: expected True, False or None, got {type(value).__name__}")


def check_seed(name: str, value: Any, *, allow_none: bool = True) -> int | None:
    """A seed: an integer in ``[0, 2**64 - 1]`` (what ``torch.Generator.manual_seed`` takes), or ``None``.

    Raises:
        TypeError: not an integer (``"abc"``, ``1.5``, ``True``).
        ValueError: negative or too large.
    """
    if value is None and allow_none:
        return None
    return check_int(name, value, minimum=0, maximum=MAX_SEED,
                     hint="None draws a random seed" if allow_none else "")


def check_device(name: str, value: Any) -> torch.device:
    """``torch.device(value)`` with an error that names the field and the devices torch knows.

    Raises:
        ValueError: ``value`` does not name a device (``"tpu"``, ``3.5``), or names a CUDA/MPS
            device this machine does not have.
    """
    try:
        device = torch.device(value)
    except (RuntimeError, TypeError):
        raise InvalidValueError(f"{name}={value!r} is not a torch device: expected 'cpu', 'cuda', 'cuda:<index>' or 'mps'"
                         ) from None
    if device.type == "cuda" and not torch.cuda.is_available():
        raise InvalidValueError(f"{name}={value!r}: this machine has no CUDA device (torch.cuda.is_available() is False); "
                         "use device='cpu'")
    if device.type == "cuda" and device.index is not None and device.index >= torch.cuda.device_count():
        raise InvalidValueError(f"{name}={value!r}: this machine has {torch.cuda.device_count()} CUDA device(s)")
    if device.type == "mps" and not torch.backends.mps.is_available():
        raise InvalidValueError(f"{name}={value!r}: MPS is not available on this machine; use device='cpu'")
    return device


def check_choice(name: str, value: Any, allowed: Iterable[Any]) -> Any:
    """``value`` when it is one of ``allowed``.

    Raises:
        ValueError: it is not; the message lists ``allowed``.
    """
    allowed = tuple(allowed)
    if value not in allowed:
        raise InvalidValueError(f"{name}={value!r} is not allowed: expected one of {', '.join(map(repr, allowed))}")
    return value
