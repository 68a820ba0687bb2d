"""``python -m gpm``: the command line (:mod:`gpm.app.cli`)."""

from gpm.app.cli import main

raise SystemExit(main())
