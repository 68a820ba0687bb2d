"""Identification of the GPM2002 from logged encoder angles and motor commands (built on :mod:`gpm`)."""
