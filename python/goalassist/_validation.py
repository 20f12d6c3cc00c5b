"""Input checks at the public boundary: each error names the argument and what it expects."""

from __future__ import annotations

import contextlib
import math
import os
import numbers
import operator

import numpy as np


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong type (a string, ``None``, a complex or object array where
    real numbers are expected). Both a ``TypeError`` (Python's convention for a wrong type)
    and a ``ValueError`` (the project's one family for bad input), so either ``except``
    catches it; the message names the argument."""


def float_array(value, name: str) -> np.ndarray:
    """`value` as a float64 array of any shape (NaN and inf kept for the caller to judge).

    Strings, bytes, ``None``, dicts, complex numbers and objects that are not real numbers
    raise `ArgumentTypeError` naming `name` (complex values are never truncated to their
    real part); a ragged nested sequence raises ``ValueError`` naming `name`.
    """
    if value is None or isinstance(value, (str, bytes)):
        raise ArgumentTypeError(f"{name} must be an array of real numbers, got {type(value).__name__}")
    try:
        a = np.asarray(value)
    except ValueError as e:  # a ragged nested sequence
        raise ValueError(f"{name} must be a rectangular array of real numbers ({e})") from None
    if a.dtype.kind in "fiu":
        return a.astype(np.float64, copy=False)
    if a.dtype.kind == "b":
        raise ArgumentTypeError(f"{name} must be an array of real numbers, got booleans")
    if a.dtype.kind == "c":
        raise ArgumentTypeError(f"{name} must be an array of real numbers: complex data not supported (the imaginary part would be dropped)")
    if a.dtype.kind in "USV":
        raise ArgumentTypeError(f"{name} must be an array of real numbers, got dtype {a.dtype}")
    try:
        if any(x is None or isinstance(x, (str, bytes, bool, complex, np.bool_, np.complexfloating)) for x in a.ravel().tolist()):
            raise TypeError("None, strings, booleans or complex numbers inside")  # numpy would cast them silently
        return a.astype(np.float64)
    except (TypeError, ValueError) as e:
        raise ArgumentTypeError(f"{name} must be an array of real numbers, got {type(value).__name__} ({e})") from None


def path(value, name: str = "path") -> str:
    """`value` (str, bytes or os.PathLike) as a str path, else `ArgumentTypeError` naming `name`."""
    import os

    try:
        return os.fsdecode(os.fspath(value))
    except TypeError:
        raise ArgumentTypeError(f"{name} must be a file path (str or os.PathLike), got {type(value).__name__}") from None


def sequence(value, name: str, of: str = "items") -> list:
    """`value` (any iterable but a str, bytes or mapping) as a list, else `ArgumentTypeError`."""
    from collections.abc import Iterable, Mapping

    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        raise ArgumentTypeError(f"{name} must be an iterable of {of}, got {type(value).__name__}")
    return list(value)


def finite_array(value, name: str, shape: tuple | None = None) -> np.ndarray:
    """`value` as a C-contiguous float64 array, finite, optionally of an exact shape."""
    a = np.ascontiguousarray(float_array(value, name))
    if shape is not None and a.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return a


def positive(value, name: str) -> float:
    v = real(value, name)
    if not v > 0:
        raise ValueError(f"{name} must be > 0, got {v}")
    return v


def real(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ArgumentTypeError(f"{name} must be a real number, got {type(value).__name__}")
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


def positive_int(value, name: str, maximum: int | None = None) -> int:
    """An integer ``>= 1`` (and ``<= maximum`` when given), else a ValueError naming `name`."""
    if isinstance(value, bool):
        raise ArgumentTypeError(f"{name} must be an integer, got bool")
    try:
        v = operator.index(value)
    except TypeError:
        raise ArgumentTypeError(f"{name} must be an integer, got {type(value).__name__}") from None
    if v < 1:
        raise ValueError(f"{name} must be >= 1, got {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {v}")
    return v


def pair(value, name: str) -> tuple[float, float]:
    a = finite_array(value, name, (2,))
    return float(a[0]), float(a[1])


def reject_unknown(kwargs: dict, allowed, where: str) -> None:
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        raise TypeError(f"{where} got unexpected keyword argument(s) {unknown}; allowed: {sorted(allowed)}")


class OutOfRangeWarning(UserWarning):
    """A request outside the range a model was calibrated or planned for.

    The result is still returned (an extrapolation, a clamped weight or a throw that misses),
    and the warning says which argument left which range. Turn it into an error with
    ``warnings.simplefilter("error", goalassist.OutOfRangeWarning)``.
    """


def in_range(value, name: str, lo: float, hi: float, unit: str = "") -> float:
    """`value` as a finite float within ``[lo, hi]``, else a one-line ``ValueError``."""
    x = real(value, name)
    if not lo <= x <= hi:
        u = f" {unit}" if unit else ""
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}]{u}, got {x:g}")
    return x


def table_value(name: str, value, low: float, high: float, unit: str) -> float:
    """`value` of the table entry `name` as a float in ``[low, high]``; ValueError naming the
    entry and its range otherwise (the wording of every parameter table's check)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: {value!r} is not a number") from None
    if not (math.isfinite(x) and low <= x <= high):
        raise ValueError(f"{name} = {value} is outside its range [{low:g}, {high:g}]{' ' + unit if unit not in ('', '-') else ''}")
    return x


@contextlib.contextmanager
def atomic_path(path, suffix: str = ""):
    """A temporary file name beside `path` to write to: moved onto `path` (``os.replace``, atomic
    on one file system) when the block ends, removed if it raises, so a reader never sees a
    half-written file. `suffix` ends the temporary name for writers that go by it (``.npz``,
    ``.png``)."""
    head, name = os.path.split(os.fspath(path))
    tmp = os.path.join(head, f".{name}.{os.getpid()}.tmp{suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def output_file(path, name: str = "out"):
    """Check, before any work starts, that a file can be written at `path`.

    The folder must exist and accept a new file; `path` must not be a folder. Nothing is
    left behind. Returns the path as a ``pathlib.Path``; a problem is a one-line
    ``ValueError`` naming the argument.
    """
    import os
    from pathlib import Path

    p = Path(os.fspath(path))
    if p.is_dir():
        raise ValueError(f"{name} {str(p)!r} is a folder; give a file name")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ValueError(f"{name} {str(p)!r}: the folder {str(parent)!r} does not exist")
    _probe(parent, name, p)
    return p


def output_dir(path, name: str = "out"):
    """Check, before any work starts, that results can be written into the folder `path`.

    Creates the folder (and its parents) if needed and checks that a file can be made in it.
    Returns the path as a ``pathlib.Path``; a problem is a one-line ``ValueError`` naming
    the argument.
    """
    import os
    from pathlib import Path

    p = Path(os.fspath(path))
    if p.exists() and not p.is_dir():
        raise ValueError(f"{name} {str(p)!r} is a file, not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"{name} {str(p)!r}: cannot create the folder ({e.strerror or e})") from None
    _probe(p, name, p)
    return p


def _probe(folder, name, shown) -> None:
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".goalassist-probe-"):
            pass
    except OSError as e:
        raise ValueError(f"{name} {str(shown)!r}: cannot write in {str(folder)!r} ({e.strerror or e})") from None
