"""Pieces shared by the ``pcfs`` and ``biped`` command lines."""

from __future__ import annotations

import argparse
import math
from typing import NoReturn

__all__ = ["EXIT_USAGE", "UsageParser", "json_ready"]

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
