"""The results file of a campaign, ``results.jsonl``: one JSON row an episode.

Rows are appended and fsync'd one by one (a crash loses nothing that finished), a last line
cut short by a crash is dropped on reopening, and rows are deduplicated on their
(condition key, seed): of a key given twice the first row counts, so a resume runs only the
episodes that are missing.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import IO, Any

from biped.errors import BipedError

__all__ = ["RESULTS_FILE", "ResultsFileError", "ResultsWriter", "load_results"]

#: The results file in a campaign's output folder.
RESULTS_FILE = "results.jsonl"

#: The fields every results row has.


class ResultsFileError(BipedError):
    """A results file that cannot be read, written or resumed as asked (``--out``'s)."""


_ROW_KEYS = ("key", "terrain", "height_m", "landing", "feet", "noise", "seed", "success")


def _parse_rows(data: bytes, path: Path) -> tuple[list[dict[str, Any]], int]:
    """Rows of a results file, and the byte length of its complete lines.

    A last line without its newline (a crash mid-write) is left out; any other line that
    is not a results row raises :class:`BipedError` naming the line.
    """
    complete = data.rfind(b"\n") + 1
    rows = []
    for number, line in enumerate(data[:complete].splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except ValueError:
            raise ResultsFileError(
                f"{path} line {number} is not JSON; fix or move the file"
            ) from None
        if not isinstance(row, dict) or any(k not in row for k in _ROW_KEYS):
            raise ResultsFileError(f"{path} line {number} is not a results row (keys {_ROW_KEYS})")
        rows.append(row)
    return rows, complete


def load_results(path: str | os.PathLike) -> list[dict[str, Any]]:
    """The rows of a ``results.jsonl`` file, first row kept per (condition, seed) key.

    Raises:
        ResultsFileError: A line (but a truncated last one) is not a results row.
    """
    path = Path(path)
    if not path.exists():
        return []
    rows, _ = _parse_rows(path.read_bytes(), path)
    return _dedupe(rows)


def _dedupe(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    seen: set[tuple[str, int]] = set()
    out = []
    for row in rows:
        key = (row["key"], int(row["seed"]))
        if key not in seen:
            seen.add(key)
            out.append(row)
    return out


class ResultsWriter:
    """Append-only ``results.jsonl``, locked against a second campaign, one fsync a row."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.file: IO[bytes] = open(path, "ab+")  # closed in close()
        try:
            import fcntl

            fcntl.flock(self.file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # not POSIX: no lock
            pass
        except OSError:
            self.file.close()
            raise ResultsFileError(f"{path} is being written by another campaign") from None
        try:
            self.file.seek(0)
            rows, complete = _parse_rows(self.file.read(), path)
            self.file.truncate(complete)  # drop a line cut short by a crash
        except BaseException:
            self.file.close()
            raise
        self.rows = _dedupe(rows)
        self.keys = {(r["key"], int(r["seed"])) for r in self.rows}

    def append(self, row: dict[str, Any]) -> bool:
        """Write ``row`` unless its key is already there; True if written."""
        key = (row["key"], int(row["seed"]))
        if key in self.keys:
            return False
        line = json.dumps(row, sort_keys=True, allow_nan=False).encode() + b"\n"
        self.file.write(line)
        self.file.flush()
        os.fsync(self.file.fileno())
        self.keys.add(key)
        self.rows.append(row)
        return True

    def close(self) -> None:
        """Close the file (and release its lock)."""
        self.file.close()
