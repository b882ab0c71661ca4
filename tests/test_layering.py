"""Architecture rules from DESIGN.md: imports point down the layers and never form a cycle
(every import statement is parsed, including those inside functions), only viz/ imports
matplotlib, and the public API is curated and sorted."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import groundnav

SRC = Path(groundnav.__file__).resolve().parent

#: Layer of every top-level part of the package: a module may import its own layer and below.
#: core data < algorithms < simulation < navigation < outputs < CLI < the package entry points.
LAYERS: dict[str, int] = {
    "errors": 0, "geometry": 0, "grid": 0, "robot": 0, "registry": 0, "maps": 0,
    "scenarios": 0, "version": 0, "yamlsafe": 0, "limits": 0,
    "planning": 1, "control": 1, "costmap": 1,
    "sim": 2,
    "navigation": 3,
    "experiments": 4, "viz": 4, "ros": 4, "envs": 4,
    "cli": 5,
    "__init__": 6, "__main__": 6,
}


def _modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the package."""
    out = {}
    for f in SRC.rglob("*.py"):
        parts = list(f.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__" and len(parts) > 1:
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """groundnav modules ``name`` imports anywhere in its source (relative imports resolved)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            # ``from pkg import sub`` imports the module pkg.sub, ``from pkg import name`` pkg
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                       for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in modules:
                t = t.rpartition(".")[0]
            if t.startswith("groundnav") and t != name:
                found.add(t)
    return found


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _graph() -> dict[str, set[str]]:
    mods = _modules()
    return {m: _imports(m, f, mods) for m, f in mods.items()}


def test_every_module_has_a_layer() -> None:
    unknown = sorted({_part(m) for m in _modules()} - set(LAYERS))
    assert not unknown, f"add these parts to LAYERS (DESIGN.md): {unknown}"


def test_imports_point_down() -> None:
    upward = [
        f"{m} -> {t}"
        for m, targets in _graph().items()
        for t in targets
        if LAYERS.get(_part(t), 0) > LAYERS.get(_part(m), 0)
    ]
    assert not upward, upward


def test_no_import_cycle() -> None:
    graph = _graph()
    # a package importing its own submodules is how packages work; a submodule importing its
    # own package's __init__ back is a cycle
    state: dict[str, int] = {}
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for t in sorted(graph.get(m, ())):
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert not cycles, [" -> ".join(c) for c in cycles]


def test_layering_checks_can_fail(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text("def f():\n    from groundnav.navigation import navigator\n")
    mods = {**_modules(), "groundnav.grid": bad}
    assert "groundnav.navigation.navigator" in _imports("groundnav.grid", bad, mods)


def test_only_viz_imports_matplotlib() -> None:
    offenders = []
    for m, f in _modules().items():
        if _part(m) == "viz":
            continue
        for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            if any(n.split(".")[0] in ("matplotlib", "pylab") for n in names):
                offenders.append(m)
    assert not offenders, offenders

ALGORITHM_MODULES = [
    "groundnav.grid",
    "groundnav.geometry",
    "groundnav.robot",
    "groundnav.maps",
    "groundnav.planning",
    "groundnav.control.dwa",
    "groundnav.navigation.navigator",
    "groundnav.sim.world",
    "groundnav.sim.sensor",
    "groundnav.sim.trace",
    "groundnav.scenarios",
]


def test_algorithms_do_not_import_matplotlib() -> None:
    code = (
        "import sys\n"
        + "".join(f"import {m}\n" for m in ALGORITHM_MODULES)
        + "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'pylab'))\n"
        + "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_cli_import_is_light() -> None:
    code = (
        "import sys, groundnav.cli\n"
        "heavy = [m for m in ('matplotlib', 'dask', 'distributed') if m in sys.modules]\n"
        "print(','.join(heavy))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


PUBLIC_API = [
    "ConfigError",
    "DWAConfig",
    "DWAPlanner",
    "Evaluation",
    "GoalOccupied",
    "GroundnavError",
    "KinematicLimits",
    "MapError",
    "Navigator",
    "NoPathFound",
    "OccupancyGrid",
    "OutOfBounds",
    "Outcome",
    "Path",
    "PlanningError",
    "Pose",
    "RobotModel",
    "Scenario",
    "StartOccupied",
    "SubgoalManager",
    "Trace",
    "Twist",
    "World",
    "get_scenario",
    "load_scenario",
    "maps",
    "plan",
    "plan_cells",
    "run",
    "simulate",
    "wrap_angle",
]


def test_public_api_sorted_and_importable() -> None:
    names = groundnav.__all__
    assert names == PUBLIC_API  # a change to the public API is a deliberate act
    assert names == sorted(names)
    for n in names:
        assert hasattr(groundnav, n), n


def test_map_submodules_are_reachable_from_the_package() -> None:
    assert callable(groundnav.maps.movingai.load_scenarios)
    assert callable(groundnav.maps.ros.save)
    assert callable(groundnav.maps.load)
