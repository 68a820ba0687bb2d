"""Controllers of the GPM2002 and torque-distribution strategies (built on :mod:`gpm`)."""
