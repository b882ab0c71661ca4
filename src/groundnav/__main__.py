"""``python -m groundnav``: the same command line as ``groundnav``."""

from groundnav.cli import main

main()
