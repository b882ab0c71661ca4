"""Named, extensible registries of parts: global planners, local planners, DWA objectives.

One source of truth for every name a scenario may use. A registry maps a name to a factory; the
built-in parts are listed as ``"module:attribute"`` references, imported only when the name is
looked up, so this core module imports no algorithm and ``import groundnav`` stays cheap.

Users add parts in two ways:

- in code: ``groundnav.control.register_controller("mine", factory)`` (or the planner,
  objective and recovery equivalents), where ``factory(scenario)`` returns the part;
- from an installed package: an entry point in the group ``groundnav.controllers`` (or
  ``groundnav.planners``, ``groundnav.recoveries``) whose name is the part's name and whose
  object is the factory. Entry points are read (importlib.metadata) only when a name is not
  found among the registered ones, and loaded only when that name is used.

Examples
--------
>>> reg = Registry("widget")
>>> reg.register("double", lambda x: 2 * x)
>>> reg.make("double", 21)
42
>>> "double" in reg, "triple" in reg
(True, False)
>>> reg.get("triple")
Traceback (most recent call last):
...
groundnav.errors.ConfigError: widget must be one of ['double'], got 'triple'
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable
from importlib import metadata
from typing import Any

from groundnav.errors import ConfigError

Factory = Callable[..., Any]


class Registry:
    """Names to factories; built-ins by reference, user parts by object or entry point.

    Parameters
    ----------
    kind : str
        What the registry holds, for error messages (``"local_planner.type"``).
    group : str or None
        The entry-point group installed packages register into (None: code only).
    builtins : dict of str to str, optional
        Built-in names mapped to ``"module:attribute"`` references of their factories.

    Examples
    --------
    >>> reg = Registry("demo.type", None, {"sqrt": "math:sqrt"})
    >>> reg.register("double", lambda x: 2 * x)
    >>> reg.names(), reg.make("sqrt", 9.0), reg.make("double", 3)
    (['double', 'sqrt'], 3.0, 6)
    >>> reg.get("cube")
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: demo.type must be one of ['double', 'sqrt'], got 'cube'
    """

    def __init__(self, kind: str, group: str | None = None,
                 builtins: dict[str, str] | None = None) -> None:
        self.kind = kind
        self.group = group
        self._entries: dict[str, Factory | str] = dict(builtins or {})
        #: The names groundnav itself provides (sorted).
        self.builtins: tuple[str, ...] = tuple(sorted(builtins or {}))

    def register(self, name: str, factory: Factory, *, replace: bool = False) -> None:
        """Add ``factory`` under ``name``; an existing name needs ``replace=True``.

        Raises
        ------
        ConfigError
            When ``name`` is not a non-empty string, ``factory`` is not callable, or the name is
            taken and ``replace`` is False.
        """
        if not isinstance(name, str) or not name.strip():
            raise ConfigError(f"{self.kind} name must be a non-empty string, got {name!r}")
        if not callable(factory):
            raise ConfigError(f"{self.kind} {name!r}: factory must be callable, got "
                              f"{type(factory).__name__}")
        if name in self._entries and not replace:
            raise ConfigError(f"{self.kind} {name!r} is already registered (pass replace=True "
                              "to override it)")
        self._entries[name] = factory

    def unregister(self, name: str) -> None:
        """Remove a registered name (a no-op when it is absent)."""
        self._entries.pop(name, None)

    def _entry_points(self) -> dict[str, metadata.EntryPoint]:
        if self.group is None:
            return {}
        return {ep.name: ep for ep in metadata.entry_points(group=self.group)}

    def names(self) -> list[str]:
        """Every name a lookup can resolve: registered, built-in and installed (sorted)."""
        return sorted(set(self._entries) | set(self._entry_points()))

    def __iter__(self):  # noqa: ANN204 - iterator of names
        return iter(self.names())

    def __contains__(self, name: object) -> bool:
        if not isinstance(name, str):
            return False
        return name in self._entries or name in self._entry_points()

    def get(self, name: str) -> Factory:
        """The factory registered under ``name`` (imported or loaded on first use).

        Raises
        ------
        ConfigError
            Naming the valid names when ``name`` is unknown or its factory cannot be loaded.
        """
        entry = self._entries.get(name) if isinstance(name, str) else None
        if entry is None and isinstance(name, str):
            ep = self._entry_points().get(name)
            if ep is not None:
                try:
                    entry = ep.load()
                except Exception as exc:  # a broken plug-in must not take the caller down
                    raise ConfigError(f"{self.kind} {name!r}: entry point {ep.value!r} failed "
                                      f"to load: {type(exc).__name__}: {exc}") from exc
                self._entries[name] = entry
        if entry is None:
            raise ConfigError(f"{self.kind} must be one of {self.names()}, got {name!r}")
        if isinstance(entry, str):
            module, _, attr = entry.partition(":")
            entry = functools.reduce(getattr, attr.split("."), importlib.import_module(module))
            self._entries[name] = entry
        return entry

    def make(self, name: str, *args: Any, **kwargs: Any) -> Any:
        """Build the part: ``get(name)(*args, **kwargs)``.

        Raises
        ------
        ConfigError
            As :meth:`get`; the factory itself may raise for bad settings.
        """
        return self.get(name)(*args, **kwargs)


#: Global planners: ``factory(scenario) -> GlobalPlanner``.
PLANNERS = Registry(
    "global_planner.type",
    "groundnav.planners",
    {
        "astar": "groundnav.planning.factories:astar",
        "dijkstra": "groundnav.planning.factories:dijkstra",
        "dstar-lite": "groundnav.planning.factories:dstar_lite",
        "jps": "groundnav.planning.factories:jps",
        "lazy-theta*": "groundnav.planning.factories:lazy_theta_star",
        "theta*": "groundnav.planning.factories:theta_star",
    },
)

#: Local planners (controllers): ``factory(scenario) -> LocalPlanner``.
CONTROLLERS = Registry(
    "local_planner.type",
    "groundnav.controllers",
    {
        "dwa": "groundnav.control.dwa:from_scenario",
        "mppi": "groundnav.control.mppi:from_scenario",
        "rpp": "groundnav.control.rpp:from_scenario",
    },
)

#: DWA objectives: ``factory(config) -> Preset or list of critics`` (critics with gains).
OBJECTIVES = Registry(
    "local_planner.objective",
    None,
    {
        "fox1997": "groundnav.control.presets:fox1997",
        "pythonrobotics": "groundnav.control.presets:pythonrobotics",
        "ros": "groundnav.control.presets:ros",
    },
)

#: Recovery behaviours: ``factory(scenario) -> behaviour`` (see groundnav.navigation.recovery).
RECOVERIES = Registry(
    "navigation.recovery_behaviours",
    "groundnav.recoveries",
    {
        "back_up": "groundnav.navigation.recovery:BackUp.from_scenario",
        "clear": "groundnav.navigation.recovery:ClearSensed.from_scenario",
        "face_subgoal": "groundnav.navigation.recovery:FaceSubgoal.from_scenario",
        "follow_path": "groundnav.navigation.recovery:FollowPath.from_scenario",
        "get_clear": "groundnav.navigation.recovery:GetClear.from_scenario",
        "plan_on_sensed": "groundnav.navigation.recovery:PlanOnSensed.from_scenario",
        "replan": "groundnav.navigation.recovery:Replan.from_scenario",
        "retrace": "groundnav.navigation.recovery:Retrace.from_scenario",
        "rotate": "groundnav.navigation.recovery:Rotate.from_scenario",
        "skip_subgoal": "groundnav.navigation.recovery:SkipSubgoal.from_scenario",
        "wait": "groundnav.navigation.recovery:Wait.from_scenario",
    },
)

#: Trace exporters: ``writer(trace, path, **options) -> path`` (``Trace.to_bag`` uses "bag").
#: The writers live in the output layer; naming them here lets the simulation layer offer them
#: without an upward import.
EXPORTERS = Registry(
    "trace exporter",
    "groundnav.exporters",
    {"bag": "groundnav.ros.bag:write_bag"},
)

#: The recovery ladder a scenario gets by default (move_base / Nav2 style escalation);
#: plan_on_sensed applies only to runs without a global path, follow_path only to runs with
#: one (each skips the other).
DEFAULT_RECOVERIES = ("plan_on_sensed", "follow_path", "replan", "rotate", "back_up",
                      "skip_subgoal")
