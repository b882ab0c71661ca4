"""Figures of a tuning study: the objective per trial with the best so far, and parameter
importances (drawn here rather than by Optuna's matplotlib module, which is experimental)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from groundnav.viz.figure import LEGEND_FONTSIZE, TITLE_FONTSIZE, new_figure


def plot_history(result: Any) -> Figure:
    """Objective value of every finished trial and the best value so far, by trial number."""
    done = [r for r in result.trials if r["state"] == "complete" and r["value"] is not None]
    fig = new_figure((6.5, 4.0))
    ax = fig.add_subplot()
    n = np.array([r["number"] for r in done])
    v = np.array([r["value"] for r in done], dtype=float)
    best = np.maximum.accumulate(v) if result.direction == "maximize" else \
        np.minimum.accumulate(v)
    ax.plot(n, v, "o", color="#1f77b4", label="trial")
    ax.step(n, best, where="post", color="#d62728", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel(f"{result.objective} ({result.direction})")
    ax.set_title(f"tuning history: {result.study_name}", fontsize=TITLE_FONTSIZE)
    ax.legend(fontsize=LEGEND_FONTSIZE)
    ax.grid(alpha=0.3)
    return fig


def plot_importance(importance: dict[str, float]) -> Figure:
    """Horizontal bars of each parameter's importance (summing to 1), largest on top."""
    items = sorted(importance.items(), key=lambda kv: kv[1])
    fig = new_figure((6.5, 1.2 + 0.45 * len(items)))
    ax = fig.add_subplot()
    ax.barh([k for k, _ in items], [v for _, v in items], color="#2ca02c")
    ax.set_xlabel("importance (PED-ANOVA, sums to 1)")
    ax.set_title("parameter importance", fontsize=TITLE_FONTSIZE)
    ax.set_xlim(0, 1)
    return fig
