"""Interactive HTML run viewer: one self-contained file (script, style and data inlined).

``write_html(trace, path)`` writes a page that needs no network and no library: a hand-written
canvas script (``viewer.js`` beside this module) draws the map, the global path and each replan,
the driven trace, the robot footprint, the sensed obstacles and, when the run recorded its
samples, every candidate trajectory of the step coloured by total cost with a per-critic breakdown
of the chosen one and of any candidate clicked. A time slider and a play button step through the
run.

The data is thinned so long runs stay light: positions in millimetres as integers, at most
``max_candidates`` candidates per step (the cheapest half and an even spread of the others,
plus the chosen one) and every ``stride``-th pose of each candidate. Nothing here imports
matplotlib.
"""

from __future__ import annotations

import base64
import html
import json
import math
from importlib import resources
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from groundnav.errors import ConfigError
from groundnav.sim.trace import Trace

__all__ = ["index_html", "trace_payload", "write_html", "write_index"]

#: Largest map image (cells per side) embedded; bigger grids are max-pooled down to it.
MAX_MAP_SIDE = 1024


def _mm(a: np.ndarray) -> list[int]:
    """Flattened coordinates in integer millimetres (non-finite values become 0)."""
    a = np.nan_to_num(np.asarray(a, dtype=float), nan=0.0, posinf=0.0, neginf=0.0)
    return np.rint(a * 1000.0).astype(np.int64).ravel().tolist()


def _num(x: float) -> float | None:
    """A JSON-safe float: None for inf or NaN."""
    x = float(x)
    return round(x, 6) if math.isfinite(x) else None


def _grid_payload(grid: Any) -> dict | None:
    """The occupancy as base64 packed bits (row 0 at the bottom), pooled to ``MAX_MAP_SIDE``."""
    if grid is None or not hasattr(grid, "occupied"):
        return None
    occ = np.asarray(grid.occupied, dtype=bool)
    f = max(1, math.ceil(max(occ.shape) / MAX_MAP_SIDE))
    if f > 1:
        rows, cols = (occ.shape[0] + f - 1) // f, (occ.shape[1] + f - 1) // f
        pad = np.zeros((rows * f, cols * f), dtype=bool)
        pad[: occ.shape[0], : occ.shape[1]] = occ
        occ = pad.reshape(rows, f, cols, f).any(axis=(1, 3))
    bits = np.packbits(occ.ravel())
    return {
        "rows": int(occ.shape[0]),
        "cols": int(occ.shape[1]),
        "resolution": float(grid.resolution) * f,
        "origin": [float(grid.origin[0]), float(grid.origin[1])],
        "bits": base64.b64encode(bits.tobytes()).decode("ascii"),
    }


def _pick(cost: np.ndarray, chosen: int, k: int) -> np.ndarray:
    """Sorted indices of the candidates to keep: the ``k // 2`` cheapest, an even spread of the
    rest up to ``k``, and the chosen one."""
    n = len(cost)
    if n <= k:
        return np.arange(n)
    order = np.argsort(np.where(np.isfinite(cost), cost, np.inf), kind="stable")
    keep = set(order[: k // 2].tolist())
    for i in np.linspace(0, n - 1, k).astype(int):
        if len(keep) >= k:
            break
        keep.add(int(i))
    if 0 <= chosen < n:
        keep.add(chosen)
    return np.array(sorted(keep))


def _samples_payload(trace: Trace, k: int, max_candidates: int, stride: int) -> dict | None:
    """Step ``k``'s candidates (thinned), their total cost and per-critic scores."""
    if k >= len(trace.samples) or trace.samples[k] is None:
        return None
    trajs, cost = trace.samples[k]
    critics = trace.sample_critics[k] if k < len(trace.sample_critics) else None
    chosen = int(critics["chosen"]) if critics else -1
    keep = _pick(np.asarray(cost, dtype=float), chosen, max_candidates)
    t = np.asarray(trajs)[keep][:, ::stride, :2]
    out: dict[str, Any] = {
        "trajs": [_mm(tr) for tr in t],
        "cost": [_num(c) for c in np.asarray(cost, dtype=float)[keep]],
        "chosen": int(np.searchsorted(keep, chosen)) if chosen in keep else -1,
    }
    if critics:
        out["weights"] = {n: _num(w) for n, w in critics["weights"].items()}
        out["scores"] = {n: [_num(x) for x in np.asarray(s, dtype=float)[keep]]
                         for n, s in critics["scores"].items()}
    return out


def trace_payload(trace: Trace, *, max_candidates: int = 48, stride: int = 2) -> dict:
    """Everything the viewer draws, as a JSON-ready dict (coordinates in integer mm).

    Parameters
    ----------
    trace : Trace
        A finished run (``record_samples=True`` adds the candidates).
    max_candidates : int
        Candidates kept per step, 1 .. 10,000.
    stride : int
        Keep every ``stride``-th pose of a candidate, 1 .. 100.

    Examples
    --------
    >>> import groundnav as gn
    >>> tr = gn.run(gn.get_scenario("dwa-field"), record_samples=True)
    >>> d = trace_payload(tr, max_candidates=8)
    >>> d["outcome"], len(d["poses"]) == 3 * len(tr.poses), len(d["samples"][0]["trajs"]) <= 8
    ('reached', True, True)
    >>> sorted(d["samples"][0]["scores"])
    ['obstacle', 'speed', 'to_goal']
    """
    if not 1 <= int(max_candidates) <= 10_000:
        raise ConfigError(f"max_candidates must be 1 .. 10000, got {max_candidates!r}")
    if not 1 <= int(stride) <= 100:
        raise ConfigError(f"stride must be 1 .. 100, got {stride!r}")
    m = trace.metrics.as_dict() if trace.metrics else {}
    steps = len(trace.poses)
    return {
        "name": trace.name,
        "outcome": trace.outcome.value,
        "reason": trace.reason,
        "dt": trace.dt,
        "goal": [float(trace.goal[0]), float(trace.goal[1])],
        "goal_tolerance": trace.goal_tolerance,
        "robot": {"radius": trace.robot_radius,
                  "rect": list(trace.robot_rect) if trace.robot_rect else None},
        "sensor_range": trace.sensor_range,
        "obstacle_radius": trace.obstacle_radius,
        "grid": _grid_payload(trace.grid),
        "known": _mm(trace.known_obstacles),
        "unknown": _mm(trace.unknown_obstacles),
        "sensed_step": np.asarray(trace.unknown_sensed_step, dtype=int).tolist(),
        "poses": _mm(trace.poses),  # x, y in mm and yaw in mrad
        "twists": [_num(v) for v in np.asarray(trace.twists, dtype=float).ravel()],
        "clearances": [_num(c) for c in trace.clearances],
        "paths": [{"step": int(s), "pts": _mm(p)} for s, p in trace.global_paths],
        "subgoals": _mm(trace.subgoals),
        "predicted": [_mm(np.asarray(p)[::stride, :2]) for p in trace.predicted],
        "samples": [_samples_payload(trace, k, int(max_candidates), int(stride))
                    for k in range(min(len(trace.samples), steps))],
        "events": [{"time": e.time, "kind": e.kind, "message": e.message}
                   for e in trace.events],
        "metrics": {k: (_num(v) if isinstance(v, float) else v) for k, v in m.items()},
    }


def _asset(name: str) -> str:
    return resources.files("groundnav.viz").joinpath(name).read_text(encoding="utf-8")


def _page(title: str, payload: dict) -> str:
    data = json.dumps(payload, separators=(",", ":"), allow_nan=False)
    data = data.replace("<", "\\u003c")  # no "</script>" or "<!--" can leave the data block
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{html.escape(title)}</title>"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
        f"<style>{_asset('viewer.css')}</style></head><body>"
        f"{_asset('viewer_body.html')}"
        f"<script id=\"run-data\" type=\"application/json\">{data}</script>"
        f"<script>{_asset('viewer.js')}</script></body></html>\n"
    )


def write_html(trace: Trace, path: str | FsPath, *, title: str | None = None,
               max_candidates: int = 48, stride: int = 2) -> FsPath:
    """Write the interactive viewer of ``trace`` to ``path`` (one file) and return the path.

    See :func:`trace_payload` for ``max_candidates`` and ``stride``. Raises OSError when the
    file cannot be written.
    """
    payload = trace_payload(trace, max_candidates=max_candidates, stride=stride)
    p = FsPath(path)
    p.write_text(_page(title or f"groundnav: {trace.name}", payload), encoding="utf-8")
    return p


def index_html(title: str, rows: list[dict[str, Any]]) -> str:
    """A self-contained index page: a table of runs, each name linking to its viewer page.

    ``rows`` are dicts with ``href`` (relative link; empty for no link) and ``name`` plus any
    summary columns.
    """
    cols = [c for c in (rows[0] if rows else {}) if c != "href"]
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
    body = []
    for r in rows:
        cells = []
        for c in cols:
            v = r.get(c, "")
            text = html.escape("" if v is None else (f"{v:.4g}" if isinstance(v, float) else
                                                     str(v)))
            if c == "name" and r.get("href"):
                text = f"<a href=\"{html.escape(str(r['href']), quote=True)}\">{text}</a>"
            cells.append(f"<td>{text}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        f"<title>{html.escape(title)}</title><style>{_asset('viewer.css')}</style></head>"
        f"<body><h1>{html.escape(title)}</h1><table class=\"index\"><thead><tr>{head}</tr>"
        f"</thead><tbody>{''.join(body)}</tbody></table></body></html>\n"
    )


def write_index(path: str | FsPath, title: str, rows: list[dict[str, Any]]) -> FsPath:
    """Write :func:`index_html` to ``path`` and return the path."""
    p = FsPath(path)
    p.write_text(index_html(title, rows), encoding="utf-8")
    return p
