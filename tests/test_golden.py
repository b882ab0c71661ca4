"""Golden traces: whole navigation runs recorded before the plug-in refactor (issue 8) must
replay identically, outcome, counters, poses and twists (to 1e-9).

The cases (dwa-field under the three objectives, subgoal-12x12 in four sub-goal modes, ten BARN
worlds for both robots) and their recording script are in tests/golden/. Options added since
they were recorded are stored at the values that keep the recorded behaviour
(``local_planner.stop_check: false``, ``local_planner.fallback_objective: null``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import groundnav as gn
from groundnav.scenarios.scenario import validate_dict

GOLDEN = Path(__file__).resolve().parent / "golden"
SCENARIOS: dict[str, dict] = json.loads((GOLDEN / "scenarios.json").read_text())


@pytest.fixture(scope="module")
def recorded() -> dict[str, np.ndarray]:
    with np.load(GOLDEN / "traces.npz") as z:
        return {k: z[k] for k in z.files}


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_run_replays_the_golden_trace(name: str, recorded: dict[str, np.ndarray]) -> None:
    trace = gn.run(validate_dict(SCENARIOS[name], source=name))
    m = trace.metrics
    assert trace.outcome.value == str(recorded[f"{name}/outcome"])
    counters = [m.replans, m.recoveries, m.subgoals_reached, m.sensed_unknown]
    assert counters == recorded[f"{name}/counters"].tolist()
    np.testing.assert_allclose(trace.poses, recorded[f"{name}/poses"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(trace.twists, recorded[f"{name}/twists"], rtol=0, atol=1e-9)
