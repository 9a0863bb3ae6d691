"""Pieces shared by the ``pcfs`` and ``biped`` command lines."""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path
from typing import NoReturn

from pcfs.errors import OutputPathError

__all__ = ["EXIT_USAGE", "UsageParser", "check_output_file", "json_ready"]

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
    for folder in (out.parent, *out.parent.parents):
        if folder.exists():
            if not folder.is_dir():
                raise OutputPathError(option, path, f"{folder} is a file, not a folder")
            break
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out.parent):
            pass
    except OSError as error:
        reason = error.strerror or str(error)
        raise OutputPathError(option, path, f"cannot write in {out.parent} ({reason})") from None
    return out
