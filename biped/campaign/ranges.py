"""The value lists of ``biped stress``'s options: seed ranges and height ladders.

``--seeds 100000-100199`` (a range, both ends included), ``--seeds 3,7,11`` (a list) and
their mix ``--seeds 1-3,9``; ``--heights 0.02:0.10:0.01`` (start:stop:step, stop included
within step/1000) or a list ``0.02,0.04``. Each parser raises
:class:`argparse.ArgumentTypeError` with a one-line message naming the bad value, which
argparse prints after the flag (exit code 2).
"""

from __future__ import annotations

import argparse
import math
from collections import Counter
from collections.abc import Sequence
from decimal import Decimal, InvalidOperation

__all__ = [
    "MAX_LADDER_VALUES",
    "format_seeds",
    "ladder",
    "parse_float_list",
    "parse_heights",
    "parse_seeds",
]

#: The most values a ladder may hold (a typo such as step 0.0001 is an error, not a
#: campaign of a million conditions).
MAX_LADDER_VALUES = 1000


def _seed(text: str, whole: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a seed: {text!r} in {whole!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"negative seed {value} in {whole!r}")
    return value


def parse_seeds(text: str) -> list[int]:
    """Seeds of a ``--seeds`` value: ``A-B`` ranges (ends included) and ``N`` items.

    Args:
        text: E.g. ``100000-100199``, ``3,7,11`` or ``1-3,9``.

    Returns:
        The seeds in the order given (ranges ascending).

    Raises:
        argparse.ArgumentTypeError: An empty list or item, a part that is not a seed or a
            range of seeds, a negative seed, a range that runs backwards, or a seed given
            twice.
    """
    seeds: list[int] = []
    items = [item.strip() for item in text.split(",")]
    if not text.strip() or any(not item for item in items):
        raise argparse.ArgumentTypeError(f"empty seed in {text!r}")
    for item in items:
        if item.startswith("-"):
            raise argparse.ArgumentTypeError(f"negative seed {item!r} in {text!r}")
        first, dash, last = item.partition("-")
        if not dash:
            seeds.append(_seed(item, text))
            continue
        low, high = _seed(first.strip(), text), _seed(last.strip(), text)
        if high < low:
            raise argparse.ArgumentTypeError(f"seed range {item!r} runs backwards")
        seeds.extend(range(low, high + 1))
    if len(set(seeds)) != len(seeds):
        twice = sorted(s for s, n in Counter(seeds).items() if n > 1)
        raise argparse.ArgumentTypeError(f"seed {twice[0]} given twice in {text!r}")
    return seeds


def format_seeds(seeds: Sequence[int]) -> str:
    """Seeds as :func:`parse_seeds` reads them, runs of consecutive ones as ranges.

    ``(0, 1, 2, 5)`` gives ``0-2,5``.
    """
    parts: list[str] = []
    start = previous = None
    for seed in [*seeds, None]:
        if previous is not None and seed == previous + 1:
            previous = seed
            continue
        if start is not None:
            parts.append(str(start) if start == previous else f"{start}-{previous}")
        start = previous = seed
    return ",".join(parts)


def _decimal(text: str, whole: str) -> Decimal:
    try:
        value = Decimal(text.strip())
    except InvalidOperation:
        raise argparse.ArgumentTypeError(f"not a number: {text.strip()!r} in {whole!r}") from None
    if not value.is_finite():
        raise argparse.ArgumentTypeError(f"not a finite number: {text.strip()!r} in {whole!r}")
    return value


def ladder(start: str, stop: str, step: str) -> list[float]:
    """``start, start + step, ...`` up to ``stop`` (included within ``step / 1000``).

    The values are worked out in decimal from the texts, so ``0.02:0.10:0.01`` gives
    ``0.07``, not ``0.07000000000000001`` (a campaign's keys hold them by ``repr``).

    Raises:
        argparse.ArgumentTypeError: A part that is not a finite number, ``step <= 0``,
            ``stop < start`` or more than :data:`MAX_LADDER_VALUES` values.
    """
    whole = f"{start}:{stop}:{step}"
    a, b, d = (_decimal(t, whole) for t in (start, stop, step))
    if d <= 0:
        raise argparse.ArgumentTypeError(f"ladder step {step.strip()!r} in {whole!r} must be > 0")
    if b < a:
        raise argparse.ArgumentTypeError(f"ladder stop {stop.strip()!r} < start in {whole!r}")
    n = math.floor((b - a) / d + Decimal("0.001")) + 1
    if n > MAX_LADDER_VALUES:
        raise argparse.ArgumentTypeError(
            f"ladder {whole!r} has {n} values (at most {MAX_LADDER_VALUES})"
        )
    return [float(a + i * d) for i in range(n)]


def parse_float_list(text: str) -> list[float]:
    """Comma-separated numbers, e.g. ``0,0.5``.

    Raises:
        argparse.ArgumentTypeError: An item that is not a number.
    """
    out = []
    for item in text.split(","):
        try:
            out.append(float(item))
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {item.strip()!r}") from None
    return out


def parse_heights(text: str) -> list[float]:
    """A ``--heights`` value: a ladder ``start:stop:step`` or a comma-separated list.

    Raises:
        argparse.ArgumentTypeError: See :func:`ladder` and :func:`parse_float_list`; a
            ladder with other than three parts.
    """
    if ":" not in text:
        return parse_float_list(text)
    parts = text.split(":")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"a ladder is start:stop:step, not {text!r}")
    return ladder(*parts)
