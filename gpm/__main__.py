"""``python -m gpm``: the command line."""

from gpm.cli import main

raise SystemExit(main())
