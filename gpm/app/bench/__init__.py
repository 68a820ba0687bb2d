"""``gpm bench``: the benchmark suite (:mod:`gpm.app.bench.suite`) against the paper's closed-form
model in plain numpy (:mod:`gpm.app.bench.baseline`), and its record (:mod:`gpm.app.bench.report`)."""
