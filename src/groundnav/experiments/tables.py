"""Result tables shared by sweeps and benchmarks: cell formatting, CSV and Markdown files.

Cells are formatted once, to fixed precision, so a table written from the same simulated values
is byte-identical whichever executor produced them. CSV files are replaced atomically (written
to ``<name>.tmp`` first), so an interrupted run never leaves half a table.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from groundnav.errors import ConfigError

FLOAT_DIGITS = 4


def fmt_cell(value: Any) -> str:
    """A sweep table cell: fixed-precision floats, lower-case booleans, '' for None."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        return f"{value:.{FLOAT_DIGITS}f}"
    if hasattr(value, "value") and isinstance(value.value, str):
        return value.value
    return str(value)


def number_cell(value: Any, digits: int = FLOAT_DIGITS) -> str:
    """A benchmark table cell: fixed-precision floats, '' for NaN and infinities."""
    if isinstance(value, float):
        return f"{value:.{digits}f}" if math.isfinite(value) else ""
    return str(value)


def param_cell(value: Any) -> str:
    """A parameter value as the user would type it (``0.5``, ``2``, ``true``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


def formatted(columns: Sequence[str], rows: Iterable[dict],
              cell: Callable[[Any], str] = number_cell) -> list[dict[str, str]]:
    """``rows`` with every value of ``columns`` turned into a string by ``cell``."""
    return [{c: cell(r.get(c, "")) for c in columns} for r in rows]


def write_csv(path: Path, columns: Sequence[str], rows: Iterable[dict[str, str]]) -> Path:
    """Write formatted ``rows`` as CSV (header = ``columns``), atomically; returns ``path``."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([r.get(c, "") for c in columns])
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(buf.getvalue())
    tmp.replace(path)
    return path


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file written by :func:`write_csv`."""
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def markdown_table(columns: Sequence[str], rows: Iterable[dict[str, str]]) -> str:
    """A Markdown table of formatted ``rows`` (``|`` inside cells escaped)."""
    def esc(s: str) -> str:
        return s.replace("|", "\\|")

    lines = ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|"]
    lines += ["| " + " | ".join(esc(r.get(c, "")) for c in columns) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def typed(cell: str) -> Any:
    """A table cell back to a JSON-ready value (numbers, booleans, None for '')."""
    if cell == "":
        return None
    from groundnav.scenarios.scenario import parse_value

    try:
        v = parse_value(cell)
    except ConfigError:
        return cell
    return v if isinstance(v, (int, float, bool)) else cell
