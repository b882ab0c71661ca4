"""Experiments over many runs: sweeps, benchmarks on public data, the demo.

- :mod:`~groundnav.experiments.values`: ``--values`` and ``--worlds`` parsing;
- :mod:`~groundnav.experiments.execution` and :mod:`~groundnav.experiments.executors`: running
  tasks in-process, on local processes or on Dask;
- :mod:`~groundnav.experiments.tables`: result cells, CSV and Markdown shared by sweeps and
  benchmarks;
- :mod:`~groundnav.experiments.sweep`: parameter sweeps;
- :mod:`~groundnav.experiments.movingai` and :mod:`~groundnav.experiments.barn`: the MovingAI
  and BARN benchmarks, with their data found by :func:`groundnav.experiments.data.shared_data_dir`;
- :mod:`~groundnav.experiments.planning` and :mod:`~groundnav.experiments.demo`: timed planner
  comparisons and the demo.

Nothing here imports :mod:`groundnav.cli`; the command line imports these modules inside its
commands.
"""
