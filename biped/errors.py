"""The `biped` exception tree."""

from __future__ import annotations

from collections.abc import Iterable

from pcfs.errors import PcfsError

__all__ = ["BipedError", "FrameNotFoundError", "ModelNotFoundError"]


class BipedError(PcfsError):
    """Base class of the errors raised by :mod:`biped`."""


class ModelNotFoundError(BipedError, FileNotFoundError):
    """A robot description could not be found; the message lists where it was looked for."""

    def __init__(self, what: str, searched: Iterable[str]) -> None:
        self.what = what
        self.searched = tuple(searched)
        super().__init__(f"{what} not found (looked in: {', '.join(self.searched) or 'nowhere'})")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        # Rebuilt from the constructor's arguments: the error comes back whole from a
        # worker process (the default pickling passes the message as ``what`` alone).
        return type(self), (self.what, self.searched)

    def __str__(self) -> str:
        return self.args[0]


class FrameNotFoundError(BipedError, KeyError):
    """A frame that the robot does not have; the message lists the frames that exist."""

    def __init__(self, name: str, frames: Iterable[str]) -> None:
        self.name = name
        self.frames = tuple(sorted(frames))
        super().__init__(name)

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.name, self.frames)

    def __str__(self) -> str:
        return f"frame {self.name!r} not found; frames: {', '.join(self.frames)}"
