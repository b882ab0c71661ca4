"""Exception hierarchy: every error a user can cause names the field, value and what is valid."""

from __future__ import annotations

import reprlib


class GroundnavError(Exception):
    """Base class of every error groundnav raises on purpose.

    Catch it to handle any user-caused failure; the message is one line naming the field, the
    value and what is valid.

    Examples
    --------
    >>> issubclass(StartOccupied, PlanningError), issubclass(PlanningError, GroundnavError)
    (True, True)
    """


class MapError(GroundnavError):
    """A map file or map description is malformed or cannot be read."""


class ConfigError(GroundnavError, ValueError):
    """A parameter or scenario value is invalid (NaN, negative, out of range, unknown key).

    Also a ``ValueError``, so code that catches ``ValueError`` for bad arguments keeps working.
    """


class PlanningError(GroundnavError):
    """A global planning query cannot be answered."""


class OutOfBounds(PlanningError):
    """The start or goal lies outside the map."""


class StartOccupied(PlanningError):
    """The start lies inside an obstacle."""


class GoalOccupied(PlanningError):
    """The goal lies inside an obstacle."""


class NoPathFound(PlanningError):
    """The goal cannot be reached from the start."""


def short_repr(value: object, limit: int = 80) -> str:
    """``repr(value)`` cut to at most ``limit`` characters, on one line, in bounded time.

    Error messages show user values through this so that a huge or deeply shared value (a YAML
    alias bomb expands to billions of elements) cannot make the message itself slow or long:
    containers are summarised by :class:`reprlib.Repr` (a few items per level, a few levels),
    and a long result keeps its head and tail around ``...``.

    Parameters
    ----------
    value : object
        What to show.
    limit : int
        Most characters returned.

    Returns
    -------
    str

    Examples
    --------
    >>> short_repr("x" * 100, 20)
    "'xxxxxxxx...xxxxxxx'"
    >>> short_repr([1] * 100)
    '[1, 1, 1, 1, 1, 1, ...]'
    """
    text = _REPR.repr(value)
    text = text.replace("\n", "\\n").replace("\r", "\\r")
    if len(text) <= limit:
        return text
    keep = max(limit - 3, 2)
    head = (keep + 1) // 2
    return text[:head] + "..." + text[len(text) - (keep - head):]


def _make_repr() -> reprlib.Repr:
    r = reprlib.Repr()
    r.maxlevel = 3
    r.maxlist = r.maxtuple = r.maxset = r.maxfrozenset = r.maxdeque = r.maxarray = 6
    r.maxdict = 4
    r.maxstring = r.maxother = r.maxlong = 200
    return r


_REPR = _make_repr()
