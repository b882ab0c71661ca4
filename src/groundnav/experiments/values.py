"""Values typed on the command line for sweeps and benchmarks, parsed before any work starts.

``parse_values`` reads a sweep's ``--values`` (a comma list or an inclusive ``START:STOP:COUNT``
range); ``parse_worlds`` reads the BARN benchmark's ``--worlds`` (a ``START:STOP[:STEP]`` range);
``int_list`` writes a list of integers back in a short form for messages.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from groundnav.errors import ConfigError


def _number(text: str) -> float:
    from groundnav.scenarios.scenario import parse_value

    v = parse_value(text)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(f"{text!r} in a range START:STOP:COUNT must be a finite number")
    return float(v)


def parse_values(text: str) -> list:
    """``"0.5,1,2,5"`` (each item parsed with YAML rules) or ``"start:stop:count"`` (inclusive
    linspace, ``count >= 1``) -> list of values.

    Examples
    --------
    >>> parse_values("0.5,1,fox1997")
    [0.5, 1, 'fox1997']
    >>> parse_values("1:2:5")
    [1.0, 1.25, 1.5, 1.75, 2.0]
    """
    from groundnav.scenarios.scenario import parse_value

    s = str(text).strip()
    if not s:
        raise ConfigError(
            "--values is empty; give a comma list such as 0.5,1,2 or START:STOP:COUNT"
        )
    parts = s.split(":")
    if len(parts) > 1 and "," not in s:
        if len(parts) != 3:
            raise ConfigError(
                f"--values {text!r}: a range is START:STOP:COUNT (e.g. 0.5:2:4), got "
                f"{len(parts)} field(s)"
            )
        start, stop = _number(parts[0]), _number(parts[1])
        count = parse_value(parts[2])
        if isinstance(count, bool) or not isinstance(count, int) or count < 1:
            raise ConfigError(
                f"--values {text!r}: COUNT must be an integer >= 1, got {parts[2]!r}"
            )
        if count == 1:
            return [start]
        step = (stop - start) / (count - 1)
        return [float(f"{start + i * step:.12g}") for i in range(count)]
    items = [p.strip() for p in s.split(",")]
    if any(not p for p in items):
        raise ConfigError(f"--values {text!r} has an empty item; give e.g. 0.5,1,2")
    return [parse_value(p) for p in items]


def parse_worlds(text: str) -> range:
    """``"0:300:2"`` (start:stop:step, stop exclusive), ``"0:300"`` or ``"12"`` -> a range.

    Examples
    --------
    >>> parse_worlds("0:10:2"), parse_worlds("7")
    (range(0, 10, 2), range(7, 8))
    """
    parts = str(text).strip().split(":")
    try:
        nums = [int(p) for p in parts]
    except ValueError:
        raise ConfigError(
            f"--worlds {text!r} must be START:STOP[:STEP] or one world index (integers)"
        ) from None
    if len(nums) == 1:
        return range(nums[0], nums[0] + 1)
    if len(nums) not in (2, 3) or (len(nums) == 3 and nums[2] < 1):
        raise ConfigError(f"--worlds {text!r} must be START:STOP[:STEP] with STEP >= 1")
    return range(*nums)


def int_list(values: Sequence[int], limit: int = 6) -> str:
    """``0, 2, ..., 298`` for an arithmetic run, else the first values, ``...`` and the last.

    Examples
    --------
    >>> int_list(range(0, 300, 2))
    '0, 2, ..., 298'
    """
    vals = list(values)
    if len(vals) <= limit:
        return ", ".join(map(str, vals))
    steps = {b - a for a, b in zip(vals, vals[1:], strict=False)}
    if len(steps) == 1:
        return f"{vals[0]}, {vals[1]}, ..., {vals[-1]}"
    return ", ".join(map(str, vals[: limit - 1])) + f", ..., {vals[-1]}"
