"""Pieces shared by the ``pcfs`` and ``biped`` command lines."""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import IO, NoReturn

from tqdm import tqdm

from pcfs.errors import InvalidParameterError, OutputPathError, PcfsError

__all__ = [
    "EXIT_USAGE",
    "DefaultsHelpFormatter",
    "RunProgress",
    "UsageParser",
    "check_output_dir",
    "check_output_file",
    "flag_message",
    "json_ready",
]

#: Exit code of a user mistake (bad value, unknown name).
EXIT_USAGE = 2


class UsageParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit code 2.

    Its help shows each option's default (:class:`DefaultsHelpFormatter`, unless another
    ``formatter_class`` is given).
    """

    def __init__(self, *args: object, **kwargs: object) -> None:
        kwargs.setdefault("formatter_class", DefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        """Print ``message`` as one line and exit with code 2."""
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Help that shows each option's default, as ``(default: ...)``.

    An option whose default is None (worked out at run time) or a switch (``store_true``)
    is left as it is: its help says in words what it defaults to.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.default is None or isinstance(action.default, bool) or "default" in text:
            return text
        return super()._get_help_string(action)


def flag_message(error: PcfsError, flags: Mapping[str, str]) -> str:
    """The one-line message of ``error``, naming the command-line flag it refused.

    Args:
        error: A parameter error raised by the library (its ``name`` is the parameter's,
            as ``"h [m]"``).
        flags: Parameter name to the flag that sets it (``{"h [m]": "--h"}``).

    Returns:
        ``argument --h: invalid h [m]: 1.0 (must be <= 0.1)`` (argparse's own form;
        ``argument --grid: 600 (must be <= 500)`` for an error named after the flag
        itself), or the error's message as it is when no flag sets that parameter.
    """
    if isinstance(error, InvalidParameterError):
        if error.name.startswith("--"):  # the command line's own bound on a flag
            return f"argument {error.name}: {error.value!r} (must be {error.requirement})"
        if error.name in flags:
            return f"argument {flags[error.name]}: {error}"
    return str(error)


class RunProgress:
    """A progress bar (tqdm, on stderr) of a run that reports the fraction it has done.

    Call it with the fraction done (the episodes' ``progress`` callback); :meth:`finish`
    once the run has ended, early or not, takes the bar to 100 %.

    Args:
        label: What runs (``"walking"``).
        total: The run's planned length, in ``unit`` (its simulated time [s]); the bar
            is off for one that is not finite and > 0.
        unit: The unit of ``total``.
        enabled: Show the bar; None: only when ``file`` is a terminal.
        file: Where to draw it (default: stderr).
    """

    def __init__(
        self,
        label: str,
        total: float,
        unit: str = "s",
        enabled: bool | None = None,
        file: IO[str] | None = None,
    ) -> None:
        self._total = float(total)
        if not (math.isfinite(self._total) and self._total > 0.0):
            enabled = False  # nothing to show: the run itself refuses such a length
        self._bar = tqdm(
            total=self._total,
            desc=label,
            unit=unit,
            file=sys.stderr if file is None else file,
            disable=None if enabled is None else not enabled,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} "
            + unit
            + " [{elapsed}<{remaining}]",
        )

    @property
    def fraction(self) -> float:
        """The share of the bar filled so far [-]."""
        return self._bar.n / self._bar.total if self._bar.total else 1.0

    def __call__(self, fraction: float) -> None:
        """Move the bar to ``fraction`` [-] of the planned total."""
        self._bar.update(max(0.0, fraction * self._total - self._bar.n))

    def finish(self, done: float | None = None) -> None:
        """The run has ended: fill the bar to 100 % and close it.

        Args:
            done: How much the run did, in ``unit`` (a walk that crossed its course
                early: its simulated time); the bar's total becomes it. None: the
                planned total.
        """
        if done is not None:
            self._bar.total = float(done)
        self._bar.update(self._bar.total - self._bar.n)
        self._bar.close()

    def close(self) -> None:
        """Close the bar where it is (the run failed)."""
        self._bar.close()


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
