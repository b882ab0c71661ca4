"""Short, still-distinct numbers in figure titles and legend labels.

Sweep labels arrive as text such as ``predict_time=1.505050505``; a panel title needs
``predict_time=1.505``. :func:`short_numbers` rewrites every decimal literal with a fractional
part or an exponent to the fewest significant digits (at least four, ``%.4g``-style) that keep
labels that differed still different, so shortening never merges two runs' titles.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

MIN_DIGITS = 4
MAX_DIGITS = 17

_DECIMAL = re.compile(r"(?<![\w.])[-+]?(?:\d+\.\d*|\.\d+|\d+(?=[eE]))(?:[eE][-+]?\d+)?(?![\w.])")


def _shorten(text: str, digits: int) -> str:
    return _DECIMAL.sub(lambda m: f"{float(m.group()):.{digits}g}", text)


def short_numbers(labels: Sequence[str]) -> list[str]:
    """``labels`` with decimals shortened to the fewest digits >= :data:`MIN_DIGITS` that keep
    distinct labels distinct; integers and words are left alone."""
    labels = [str(s) for s in labels]
    distinct = len(set(labels))
    for digits in range(MIN_DIGITS, MAX_DIGITS + 1):
        out = [_shorten(s, digits) for s in labels]
        if len(set(out)) == distinct:
            return out
    return labels


__all__ = ["MIN_DIGITS", "short_numbers"]
