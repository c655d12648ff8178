"""Argument checks shared by every Python-layer constructor and function.

Each check raises :class:`uqrotor.errors.InvalidInputError` with a message of the form
``<name> must be <what is allowed>, got <value>`` so users see at once what to change.

Config files: :func:`read_text_file` reads a config or data file (a binary or non-UTF-8 file
is a :class:`~uqrotor.errors.ConfigError` naming the file), :func:`check_keys` refuses an
unknown key of one table (naming the closest valid key, ``difflib``), :func:`check_schema`
applies it to every table of a document from one declaration ``{table path: {key: meaning
(units)}}``; :func:`check_output_path` checks an output file (folder exists and is writable,
suffix allowed) before any work.
"""

from __future__ import annotations

import difflib
import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from uqrotor.errors import ConfigError, InvalidInputError

__all__ = [
    "read_text_file",
    "check_keys",
    "check_schema",
    "check_output_path",
    "check_finite",
    "check_positive",
    "check_nonnegative",
    "check_range",
    "check_choice",
    "check_int",
    "check_array_finite",
]


def _fmt(value: Any) -> str:
    return repr(value) if isinstance(value, str) else f"{value}"


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def check_finite(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as float, or raise if it is not a finite real number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{name} must be a finite number{_unit(unit)}, got {_fmt(value)}") from None
    if not math.isfinite(v):
        raise InvalidInputError(f"{name} must be a finite number{_unit(unit)}, got {_fmt(value)}")
    return v


def check_positive(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as float, or raise unless it is finite and > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if not (math.isfinite(v) and v > 0.0):
        raise InvalidInputError(
            f"{name} must be a finite number > 0{_unit(unit)}, got {_fmt(value)}")
    return v


def check_nonnegative(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as float, or raise unless it is finite and >= 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if not (math.isfinite(v) and v >= 0.0):
        raise InvalidInputError(
            f"{name} must be a finite number >= 0{_unit(unit)}, got {_fmt(value)}")
    return v


def check_range(name: str, value: Any, low: float, high: float, unit: str = "", *,
                low_inclusive: bool = True, high_inclusive: bool = True) -> float:
    """Return ``value`` as float, or raise unless it lies in the given interval."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    ok_low = v >= low if low_inclusive else v > low
    ok_high = v <= high if high_inclusive else v < high
    if not (math.isfinite(v) and ok_low and ok_high):
        lb = "[" if low_inclusive else "("
        rb = "]" if high_inclusive else ")"
        raise InvalidInputError(
            f"{name} must lie in {lb}{low:g}, {high:g}{rb}{_unit(unit)}, got {_fmt(value)}")
    return v


def check_choice(name: str, value: Any, allowed: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``allowed``, else raise listing the choices."""
    allowed = tuple(allowed)
    if value not in allowed:
        choices = ", ".join(repr(a) for a in allowed)
        raise InvalidInputError(f"{name} must be one of {choices}, got {_fmt(value)}")
    return value


def check_int(name: str, value: Any, minimum: int | None = None) -> int:
    """Return ``value`` as int, or raise unless it is an integer (>= minimum)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidInputError(f"{name} must be an integer, got {_fmt(value)}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise InvalidInputError(f"{name} must be an integer >= {minimum}, got {v}")
    return v


def check_array_finite(name: str, value: Any, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """Return ``value`` as a float64 array, or raise if it has NaN/inf or the wrong shape."""
    arr = np.asarray(value, dtype=float)
    if shape is not None and arr.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must contain only finite numbers, got {arr!r}")
    return arr


# --------------------------------------------------------------------------------------------
# config files
# --------------------------------------------------------------------------------------------
def read_text_file(path: str | os.PathLike, what: str = "config file",
                   error: type[ConfigError] = ConfigError) -> str:
    """The text of a UTF-8 file; ``error`` (a :class:`ConfigError`) naming the file otherwise.

    Parameters
    ----------
    path : path-like
    what : str
        What the file is, for the message ("rig file", "campaign config", ...).
    error : type
        ConfigError or a subclass (e.g. MeasurementFileError).
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise error(f"cannot read the {what}: {exc.strerror or exc}", file=str(p)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        bad = data[exc.start:exc.start + 1]
        raise error(f"{what} must be a UTF-8 text file, got byte 0x{bad.hex()} at offset "
                    f"{exc.start} (a binary file, or text in another encoding: save it as "
                    "UTF-8)", file=str(p)) from None


def _describe(allowed: Iterable[str] | Mapping[str, str]) -> str:
    if isinstance(allowed, Mapping):
        return ", ".join(f"{k} ({v})" if v else k for k, v in sorted(allowed.items()))
    return ", ".join(sorted(allowed))


def unknown_key_message(key: str, allowed: Iterable[str] | Mapping[str, str],
                        what: str = "key") -> str:
    """``is not a <what>; did you mean 'x'? allowed: a (meaning), b, ...``."""
    names = list(allowed)
    close = difflib.get_close_matches(key, names, n=1, cutoff=0.6)
    hint = f"; did you mean {close[0]!r}?" if close else ";"
    return f"is not a {what}{hint} allowed: {_describe(allowed)}"


def check_keys(table: Mapping, allowed: Iterable[str] | Mapping[str, str], *,
               file: str | None = None, path: str = "", what: str = "key",
               error: type[ConfigError] = ConfigError) -> None:
    """Raise ``error`` naming the first key of ``table`` not in ``allowed``.

    Parameters
    ----------
    table : mapping
        One parsed TOML/JSON table.
    allowed : iterable of str or mapping of str to str
        Valid keys (a mapping gives each key's meaning and units, shown in the message).
    file : str, optional
        File name for the message.
    path : str
        Dotted path of the table (``"disks[0]"``), prefixed to the key in the message.
    what : str
        Noun of a key of this table (``"[[disks]] key"``).
    """
    for k in table:
        if k not in allowed:
            raise error(unknown_key_message(str(k), allowed, what), file=file,
                        key=f"{path}.{k}" if path else str(k))


def check_schema(doc: Mapping, schema: Mapping[str, Mapping[str, str]], *,
                 file: str | None = None, root: str = "", top: str = "table") -> None:
    """Check the keys of every table of ``doc`` against ``schema``, recursively.

    ``schema`` maps a table path without indices (``""`` the document, ``"shaft"``,
    ``"shaft.sections"``, ``"disks"``) to its keys ``{key: meaning (units)}``. A key whose
    value is a table or an array of tables and whose path is in ``schema`` is checked in turn;
    tables not in ``schema`` are left to their parser. Adding a key to a format is one line
    in its schema. The message names the file, the key with its indices, the closest valid
    key and the allowed ones.

    Parameters
    ----------
    doc : mapping
        Parsed document.
    schema : mapping
        Table path -> allowed keys.
    file : str, optional
    root : str
        Path of ``doc`` itself in ``schema`` (``""``: the document).
    top : str
        Noun of a key of the document (``"rig table"``).
    """
    def walk(table: Mapping, spath: str, shown: str, array: bool) -> None:
        what = top if not spath else (f"[[{spath}]] key" if array else f"[{spath}] key")
        check_keys(table, schema[spath], file=file, path=shown, what=what)
        for k, v in table.items():
            sub = f"{spath}.{k}" if spath else str(k)
            if sub not in schema:
                continue
            name = f"{shown}.{k}" if shown else str(k)
            if isinstance(v, Mapping):
                walk(v, sub, name, False)
            elif isinstance(v, list):
                for i, t in enumerate(v):
                    if isinstance(t, Mapping):
                        walk(t, sub, f"{name}[{i}]", True)

    walk(doc, root, root, False)


def check_output_path(name: str, path: str | os.PathLike,
                      suffixes: Iterable[str] | None = None) -> Path:
    """Check an output file before any work: suffix, existing writable folder, not a folder.

    Parameters
    ----------
    name : str
        Option or key that gave the path (``"--figure"``), for the message.
    path : path-like
    suffixes : iterable of str, optional
        Allowed suffixes (lower case, with the dot).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InvalidInputError
    """
    p = Path(path)
    if suffixes is not None:
        allowed = tuple(suffixes)
        if p.suffix.lower() not in allowed:
            raise InvalidInputError(f"{name} must end in {', '.join(allowed)}, got "
                                    f"{str(path)!r}")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise InvalidInputError(f"{name} must be in an existing folder, got {str(path)!r} "
                                f"({str(folder)!r} does not exist)")
    if p.is_dir():
        raise InvalidInputError(f"{name} must be a file path, got the folder {str(path)!r}")
    import tempfile

    try:  # a real write: os.access says yes to root on read-only mounts
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError:
        raise InvalidInputError(f"{name} must be in a writable folder, got {str(path)!r} "
                                f"({str(folder)!r} is not writable)") from None
    if p.exists() and not os.access(p, os.W_OK):
        raise InvalidInputError(f"{name} must be a writable file, got {str(path)!r} "
                                "(the file exists and is read-only)")
    return p
