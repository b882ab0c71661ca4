"""``groundnav scenarios``: the built-in scenarios, one line each."""

from __future__ import annotations

import typer

from groundnav.cli.common import clean_errors


def builtin_descriptions() -> dict[str, str]:
    """Name -> one-line description of each built-in scenario, in name order.

    Read from the shipped YAML files with PyYAML alone: a listing needs no validation, and
    leaving pydantic (about 0.2 s to import) to the commands that load a scenario keeps this
    command as quick as ``--help``. The built-in files are validated by the test suite, which
    also checks that these descriptions are the validated scenarios' ones.
    """
    from importlib import resources

    import yaml

    folder = resources.files("groundnav") / "scenarios"
    files = {f.name[: -len(".yaml")]: f for f in folder.iterdir() if f.name.endswith(".yaml")}
    out: dict[str, str] = {}
    for name in sorted(files):
        data = yaml.safe_load(files[name].read_text(encoding="utf-8")) or {}
        out[name] = " ".join(str(data.get("description", "")).split())
    return out


@clean_errors
def scenarios() -> None:
    """List the built-in scenarios."""
    for name, desc in builtin_descriptions().items():
        typer.echo(f"{name}: {desc}")
