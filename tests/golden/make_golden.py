"""Record the golden navigation traces that tests/test_golden.py replays.

Run from the repository root (it needs ``../shared/data/barn`` for the BARN cases):

    python tests/golden/make_golden.py

or, to re-record only the stored cases whose names contain a word (their stored scenarios
replayed on the current code, every other case kept as it is):

    python tests/golden/make_golden.py --rerecord ros --rerecord barn

Each case stores the validated scenario (as JSON, so the replay does not depend on where the
scenario builders live) and the run's outcome, poses, twists and counters. Re-record only on a
deliberate behaviour change, and say so in the commit message.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
BARN_WORLDS = (0, 2, 4, 6, 8, 10, 12, 14, 16, 18)


def cases() -> dict[str, dict]:
    """Scenario dicts by case name: the classic exercises and ten BARN worlds per robot."""
    import groundnav as gn

    out: dict[str, dict] = {}
    field = gn.get_scenario("dwa-field").model_dump(mode="json")
    for objective in ("pythonrobotics", "fox1997", "ros"):
        d = json.loads(json.dumps(field))
        d["local_planner"]["objective"] = objective
        out[f"dwa-field-{objective}"] = d
    sub = gn.get_scenario("subgoal-12x12").model_dump(mode="json")
    modes = {
        "stride": {"navigation": {"subgoal_mode": "stride"}},
        "lookahead": {"navigation": {"subgoal_mode": "lookahead"}},
        "final": {"navigation": {"follow_global": False}},
        "no-global": {"global_planner": {"type": "none"}, "navigation": {"follow_global": False}},
    }
    for mode, change in modes.items():
        d = json.loads(json.dumps(sub))
        for section, values in change.items():
            d[section].update(values)
        out[f"subgoal-12x12-{mode}"] = d
    from groundnav.experiments import barn
    from groundnav.experiments.data import shared_data_dir

    cylinders, _ = barn.load_barn(shared_data_dir() / "barn")
    for robot in ("circle", "rectangle"):
        for w in BARN_WORLDS:
            sc = barn.barn_scenario(w, cylinders[w], robot)
            out[f"barn-{w}-{robot}"] = sc.model_dump(mode="json")
    return out


def record(scenario: dict) -> dict[str, np.ndarray]:
    """Run one scenario and keep what the replay compares."""
    import groundnav as gn
    from groundnav.scenarios.scenario import validate_dict

    trace = gn.run(validate_dict(scenario, source="golden"))
    m = trace.metrics
    return {
        "outcome": np.array(trace.outcome.value),
        "poses": trace.poses,
        "twists": trace.twists,
        "counters": np.array([m.replans, m.recoveries, m.subgoals_reached, m.sensed_unknown]),
    }


def store(arrays: dict[str, np.ndarray], name: str, scenario: dict) -> None:
    """Record case ``name`` into ``arrays`` (keys ``name/...``) and say how it ended."""
    rec = record(scenario)
    for key, value in rec.items():
        arrays[f"{name}/{key}"] = value
    print(f"{name}: {rec['outcome']} after {len(rec['poses']) - 1} steps", file=sys.stderr)


def rerecord(words: list[str]) -> None:
    """Re-run the stored cases whose names contain one of ``words``; keep the others."""
    stored = json.loads((HERE / "scenarios.json").read_text())
    with np.load(HERE / "traces.npz") as z:
        arrays = {k: z[k] for k in z.files}
    for name, scenario in stored.items():
        if any(w in name for w in words):
            store(arrays, name, scenario)
    np.savez_compressed(HERE / "traces.npz", **arrays)


def main() -> None:
    args = sys.argv[1:]
    if args:
        if len(args) % 2 or any(a != "--rerecord" for a in args[::2]):
            sys.exit("usage: make_golden.py [--rerecord WORD]...")
        rerecord(args[1::2])
        return
    all_cases = cases()
    arrays: dict[str, np.ndarray] = {}
    for name, scenario in all_cases.items():
        store(arrays, name, scenario)
    (HERE / "scenarios.json").write_text(json.dumps(all_cases, indent=1, sort_keys=True) + "\n")
    np.savez_compressed(HERE / "traces.npz", **arrays)


if __name__ == "__main__":
    main()
