"""Pieces shared by the ``pcfs`` and ``biped`` command lines."""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path
from typing import NoReturn

from pcfs.errors import OutputPathError

__all__ = ["EXIT_USAGE", "UsageParser", "check_output_dir", "check_output_file", "json_ready"]

#: Exit code of a user mistake (bad value, unknown name).
EXIT_USAGE = 2


class UsageParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``message`` as one line and exit with code 2."""
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def json_ready(value: object) -> object:
    """Replace non-finite floats by ``None`` (recursively) so the output is strict JSON."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v) for v in value]
    return value


def check_output_file(
    option: str, path: str | Path | None, suffixes: tuple[str, ...] | None = None
) -> Path | None:
    """Check, before a long run, that an output file can be written; returns its path.

    Its name must end in one of ``suffixes`` (any name if None); its folder is created if
    missing, and a temporary file is created in it and removed. A command that checks
    its outputs first does not compute for minutes and then fail to write its result.

    Args:
        option: The option that named the file, for the message (``"--video"``).
        path: The file (None or empty: no file asked for, nothing checked).
        suffixes: Allowed endings, lower case with the dot (``(".mp4", ".gif")``).

    Raises:
        OutputPathError: a wrong ending, a path that is a folder, a parent that is a
            file, or a folder that cannot be created or written.
    """
    if not path:
        return None
    out = Path(path)
    if suffixes is not None and out.suffix.lower() not in suffixes:
        raise OutputPathError(option, path, f"must end in {' or '.join(suffixes)}")
    if out.is_dir():
        raise OutputPathError(option, path, "is a folder, not a file")
    _check_folder(option, path, out.parent)
    return out


def check_output_dir(option: str, path: str | Path) -> Path:
    """Check, before a long run, that an output folder can be written; returns its path.

    The folder is created if missing, and a temporary file is created in it and removed.

    Args:
        option: The option that named the folder, for the message (``"--out"``).
        path: The folder.

    Raises:
        OutputPathError: a path that is a file, a parent that is a file, or a folder that
            cannot be created or written.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise OutputPathError(option, path, "is a file, not a folder")
    _check_folder(option, path, out)
    return out


def _check_folder(option: str, path: str | Path, folder: Path) -> None:
    """Raise :class:`OutputPathError` unless ``folder`` can be created and written in."""
    for parent in (folder, *folder.parents):
        if parent.exists():
            if not parent.is_dir():
                raise OutputPathError(option, path, f"{parent} is a file, not a folder")
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        reason = error.strerror or str(error)
        raise OutputPathError(option, path, f"cannot write in {folder} ({reason})") from None
