"""File checks shared by the map loaders: never an OSError traceback for a bad path."""

from __future__ import annotations

import os
from pathlib import Path

from groundnav.errors import GroundnavError, MapError, short_repr


def shown(path: str | os.PathLike[str]) -> str:
    """A path for an error message: quoted, on one line, at most 100 characters."""
    return short_repr(os.fspath(path), 100)


def is_file(path: Path, what: str, error: type[GroundnavError] = MapError) -> bool:
    """``path.is_file()``, but an unusable path (a name over the file system's limit of 255
    bytes per component, ENAMETOOLONG; no permission to search a folder) raises ``error``
    naming ``what`` and the path instead of OSError."""
    try:
        return path.is_file()
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise error(f"{what} {shown(path)} cannot be opened: {why}") from None


def read_bytes(path: Path, what: str, error: type[GroundnavError] = MapError) -> bytes:
    """The file's bytes, or ``error`` naming ``what``, the path and the OS's reason."""
    try:
        return path.read_bytes()
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise error(f"cannot read {what} {shown(path)}: {why}") from None
