"""Atomic file output: write to a temporary file beside the target, then rename.

A reader never sees a partial file, and an interrupted write leaves the old file (or none).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from .errors import ExportError

__all__ = ["check_target", "atomic_open", "atomic_write_text", "atomic_write_bytes"]


def check_target(path: str | os.PathLike[str], overwrite: bool) -> Path:
    """Check that ``path`` may be written: its folder exists, and it is new or ``overwrite``.

    Raises
    ------
    ExportError
        The file exists and ``overwrite`` is false, or its folder is missing or not writable.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     check_target(Path(d) / "new.su2", overwrite=False).name
    'new.su2'
    """
    target = Path(path)
    if target.exists() and not overwrite:
        raise ExportError(f"{target}: file exists; pass overwrite=True (or --force) to replace it")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise ExportError(f"{target}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ExportError(f"{target}: cannot write in {folder}: permission denied")
    return target


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w", *, overwrite: bool = True,
                encoding: str | None = "utf-8") -> Iterator[IO]:
    """Open a temporary file next to ``path``; on success it replaces ``path`` atomically.

    Raises
    ------
    ExportError
        If ``path`` exists and ``overwrite`` is false, or its folder cannot be written.
    """
    target = check_target(path, overwrite)
    folder = target.parent if str(target.parent) else Path(".")
    binary = "b" in mode
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise ExportError(f"{target}: cannot write in {folder}: {exc.strerror}") from exc
    try:
        with os.fdopen(fd, mode, encoding=None if binary else encoding) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str, *, overwrite: bool = True) -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_open`)."""
    with atomic_open(path, "w", overwrite=overwrite) as fh:
        fh.write(text)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes, *, overwrite: bool = True) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_open`)."""
    with atomic_open(path, "wb", overwrite=overwrite, encoding=None) as fh:
        fh.write(data)
