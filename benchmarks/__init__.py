"""Benchmarks of the gpm library against the paper's closed-form model in plain numpy (issue 6).

- :mod:`benchmarks.baseline`: the hand-written closed-form model and augmented PD (the baseline);
- :mod:`benchmarks.suite`: :func:`run`, the timed suite behind ``gpm bench``.

A tool like the command line: imported by :mod:`gpm.cli` only, never by gpm, controllers or
identification.
"""
