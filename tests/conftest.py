"""Shared test fixtures: Agg backend for plots, and the read-only benchmark data in ../shared."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import pytest

from groundnav.experiments.data import ENV_VAR, shared_data_dir

matplotlib.use("Agg")

SHARED_DATA = shared_data_dir()


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """The shared benchmark data folder; tests that need it skip when it is absent."""
    if SHARED_DATA is None or not SHARED_DATA.is_dir():
        where = "nowhere" if SHARED_DATA is None else str(SHARED_DATA)
        pytest.skip(f"benchmark data not found ({where}); set {ENV_VAR} or put it in "
                    "../shared/data beside the checkout")
    return SHARED_DATA


@pytest.fixture(scope="module")
def soak(request):
    """The seeded soak module (benchmarks/soak.py), imported from the benchmarks folder."""
    import sys

    bench = str(Path(__file__).resolve().parents[1] / "benchmarks")
    sys.path.insert(0, bench)
    request.addfinalizer(lambda: sys.path.remove(bench))
    import soak

    return soak


@pytest.fixture(scope="module")
def soak_run(soak):
    """``run(index, edit=None)``: seed-0 soak episode ``index``, its scenario dict changed by
    ``edit(data)`` first, checked for contact by the soak's own geometry (written apart from
    groundnav's; only the last step of a reported collision may touch); the trace."""
    import groundnav as gn
    from groundnav.scenarios.scenario import validate_dict

    def run(index: int, edit=None):
        data, truth, fp = soak.make_episode(0, index)
        if edit is not None:
            edit(data)
        trace = gn.run(validate_dict(data, source="soak"))
        checked = soak.step_clearances(trace.poses, truth, data["map"]["obstacle_radius"], fp)
        if trace.outcome.value == "collision":  # reported: its last step is the contact
            checked = checked[:-1]
        assert (checked > -1e-9).all()  # no silent contact
        return trace

    return run
