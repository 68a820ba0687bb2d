"""The application: the ``gpm`` command line, the paper's experiment runs, tables and figures, and
the benchmarks.

The composition root of the project, the only code that imports :mod:`controllers` and
:mod:`identification` beside :mod:`gpm`; nothing else in :mod:`gpm` imports it. Entry points:
:func:`gpm.app.experiments.track` and :func:`gpm.app.reproduction.reproduce` (``gpm track``,
``gpm reproduce``), :func:`gpm.app.cli.main` (the console script).
"""
