"""Where the public benchmark data (MovingAI maps, BARN worlds, ROS maps) lives.

The data is never copied into the repository: a checkout expects it in ``../shared/data`` beside
itself, and an installed groundnav is told where it is. :func:`shared_data_dir` is the one place
that decides; the BARN benchmark, the benchmark scripts and the test suite all ask it.
"""

from __future__ import annotations

import os
from os import PathLike
from pathlib import Path

ENV_VAR = "GROUNDNAV_SHARED_DATA"

#: Where the data sits relative to a checkout's root folder.
CHECKOUT_RELATIVE = Path("..") / "shared" / "data"


def _is_checkout(folder: Path) -> bool:
    """True when ``folder`` is the root of a groundnav source checkout."""
    project = folder / "pyproject.toml"
    if not (project.is_file() and (folder / "src" / "groundnav").is_dir()):
        return False
    try:
        return 'name = "groundnav"' in project.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return False


def _checkout_roots() -> list[Path]:
    """The checkouts holding the current working directory and this source file, if any."""
    roots: list[Path] = []
    starts = [Path(__file__).resolve().parent]
    try:
        starts.insert(0, Path.cwd())
    except OSError:  # the working directory was deleted
        pass
    for start in starts:
        for folder in (start, *start.parents):
            if _is_checkout(folder):
                if folder not in roots:
                    roots.append(folder)
                break
    return roots


def shared_data_dir(arg: str | PathLike[str] | None = None) -> Path | None:
    """The shared benchmark data folder (the one holding ``movingai/``, ``barn/``, ``rosmaps/``).

    Looked up in this order, the first that applies wins:

    1. ``arg``, when given (returned as it is, even if it does not exist, so the caller's error
       names the folder the user asked for);
    2. the environment variable ``GROUNDNAV_SHARED_DATA``, when set and not empty (likewise);
    3. ``<checkout>/../shared/data`` for the groundnav source checkout that contains the current
       working directory, then for the checkout this module was imported from (an editable
       install or ``PYTHONPATH=src``), when that folder exists.

    Returns None when nothing applies (an installed groundnav run outside a checkout with the
    variable unset): callers then say how to point at the data.
    """
    if arg is not None:
        return Path(arg)
    env = os.environ.get(ENV_VAR, "").strip()
    if env:
        return Path(env)
    for root in _checkout_roots():
        candidate = (root / CHECKOUT_RELATIVE).resolve()
        if candidate.is_dir():
            return candidate
    return None
