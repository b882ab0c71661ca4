"""The package version (one place: pyproject reads it, the package and CLI report it)."""

__version__ = "0.1.0"
