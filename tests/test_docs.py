"""Docs that run: the public API is documented and the docstring examples (run as doctests by
``--doctest-modules``, see pyproject) cover the package."""

from __future__ import annotations

import doctest
import importlib
import inspect
import pkgutil

import groundnav


def _modules() -> list:
    names = [m.name for m in pkgutil.walk_packages(groundnav.__path__, "groundnav.")
             if not m.name.endswith("__main__")]
    return [importlib.import_module(n) for n in names]


def test_the_package_has_enough_doctest_examples() -> None:
    finder = doctest.DocTestFinder()
    examples = sum(len(t.examples) for m in _modules() for t in finder.find(m)
                   if t.name.startswith(m.__name__))
    assert examples >= 25, examples


def test_every_public_name_has_a_docstring() -> None:
    missing = []
    for name in groundnav.__all__:
        obj = getattr(groundnav, name)
        if inspect.ismodule(obj) or callable(obj):
            doc = inspect.getdoc(obj) or ""
            if len(doc.split()) < 4:
                missing.append(name)
    assert not missing, missing
