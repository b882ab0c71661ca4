"""One bounded YAML loader for every file groundnav reads (scenarios, ROS map YAML).

``yaml.safe_load`` refuses arbitrary objects but not arbitrary *size*: a deeply nested document
overflows Python's recursion limit, and an alias bomb (``a: &a [1, 1]``, ``b: &b [*a, *a]``, ...;
the "billion laughs" attack) is a few hundred bytes that expand to billions of elements when
validated or printed. :func:`load` therefore checks the byte size first, then walks the parser's
event stream (PyYAML's parser is iterative, so this cannot recurse) counting nesting depth and
nodes *with every alias expanded*, and only then composes and constructs the document. Every
failure is one ``error`` (a :class:`~groundnav.errors.GroundnavError` subclass) on one line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import yaml

from groundnav.errors import ConfigError, GroundnavError, short_repr

__all__ = ["MAX_BYTES", "MAX_DEPTH", "MAX_NODES", "YamlDocument", "load"]

#: libyaml's safe loader when PyYAML was built with it (same results, much faster).
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

#: Largest YAML document read (bytes): 2 MiB holds a scenario listing ~130,000 obstacle points
#: (``[x, y]`` pairs) and loads in a few seconds.
MAX_BYTES: int = 2 * 1024 * 1024
#: Deepest nesting of mappings/sequences; groundnav's schemas need 4 levels.
MAX_DEPTH: int = 64
#: Most nodes (scalars, mappings, sequences) after expanding aliases: a scenario with 130,000
#: obstacle points has ~400,000.
MAX_NODES: int = 500_000


@dataclass(frozen=True)
class YamlDocument:
    """A loaded document: the constructed Python ``data`` and the composed ``node`` tree
    (``None`` for an empty document), whose marks give line numbers for error messages."""

    data: Any
    node: yaml.Node | None


def _check_events(text: str, where: str, error: type[GroundnavError], max_depth: int,
                  max_nodes: int) -> None:
    """Refuse documents deeper than ``max_depth`` or with more than ``max_nodes`` expanded
    nodes, by one pass over the parser's events (no recursion, no construction)."""
    # each open collection: [anchor, expanded node count, deepest expanded depth below it]
    stack: list[list[Any]] = []
    sizes: dict[str, tuple[int, int]] = {}  # anchor -> (expanded nodes, expanded depth)
    total = 0

    def add(count: int, depth: int) -> None:
        nonlocal total
        if stack:
            stack[-1][1] += count
            stack[-1][2] = max(stack[-1][2], depth)
        else:
            total += count
        if len(stack) + depth > max_depth:
            raise error(f"{where}: YAML nested deeper than {max_depth} levels; "
                        "groundnav files are flat mappings")
        if total + sum(s[1] for s in stack) > max_nodes:
            raise error(f"{where}: YAML has more than {max_nodes:,} values once aliases are "
                        "expanded (an alias bomb?); refused")

    for event in yaml.parse(text, Loader=_LOADER):
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            stack.append([event.anchor, 1, 0])
            add(0, 0)
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            anchor, count, depth = stack.pop()
            if anchor is not None:
                sizes[anchor] = (count, depth + 1)
            add(count, depth + 1)
        elif isinstance(event, yaml.ScalarEvent):
            if event.anchor is not None:
                sizes[event.anchor] = (1, 0)
            add(1, 0)
        elif isinstance(event, yaml.AliasEvent):
            if event.anchor not in sizes:
                open_anchors = {s[0] for s in stack}
                why = "refers to itself" if event.anchor in open_anchors else "is undefined"
                raise error(f"{where}: YAML alias *{short_repr(event.anchor, 40)[1:-1]} {why}")
            add(*sizes[event.anchor])
        elif isinstance(event, yaml.DocumentStartEvent) and (total or stack):
            raise error(f"{where}: the file holds several YAML documents; give one")


def load(
    raw: bytes | str,
    where: str,
    *,
    error: type[GroundnavError] = ConfigError,
    max_bytes: int = MAX_BYTES,
    max_depth: int = MAX_DEPTH,
    max_nodes: int = MAX_NODES,
) -> YamlDocument:
    """Parse one YAML document (UTF-8 bytes or text) within the size, depth and node limits.

    ``where`` names the source in messages (a file name); ``error`` is the exception raised for
    anything wrong: too large, not UTF-8, not YAML, too deep, too many nodes, several documents,
    or a scalar PyYAML cannot construct (a timestamp like ``2001-02-30``, an integer of more than
    4,300 digits, an empty ``!!int``).
    """
    size = len(raw) if isinstance(raw, bytes) else len(raw.encode("utf-8", "replace"))
    if size > max_bytes:
        raise error(f"{where}: YAML file is {size:,} bytes; at most {max_bytes:,} are read")
    if isinstance(raw, bytes):
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise error(f"{where}: byte {exc.start} is not valid UTF-8; save the file as UTF-8"
                        ) from None
    else:
        text = raw
    try:
        _check_events(text, where, error, max_depth, max_nodes)
        loader = _LOADER(text)
        try:
            node = loader.get_single_node()
            data = None if node is None else loader.construct_document(node)
        finally:
            loader.dispose()
    except GroundnavError:
        raise
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise error(f"{where}: not valid YAML{at}: {short_repr(what, 120)[1:-1]}") from None
    except Exception as exc:  # PyYAML's constructors fail in many ways, e.g. IndexError on "!!int"
        why = short_repr(str(exc) or type(exc).__name__, 120)[1:-1]
        raise error(f"{where}: YAML value cannot be read: {why}") from None
    return YamlDocument(data, node)
