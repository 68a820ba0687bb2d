"""A study's worker function by name (``module:qualname``): how worker processes and the study's
file name it, and how a worker finds it again."""

from __future__ import annotations

import importlib
import os
import sys
from typing import Any

from gpm import InputError
from gpm.app.studies.outcome import Work


def work_name(work: Work) -> str:
    """``module:qualname`` of ``work``, checked to resolve to ``work`` itself.

    Raises:
        gpm.InputError: a lambda, a local function, a partial, or a name that imports another object.
    """
    module = getattr(work, "__module__", None)
    qualname = getattr(work, "__qualname__", None)
    expected = "a top-level function of an importable module"
    if not callable(work) or not module or not qualname or "<" in qualname:
        raise InputError(
            f"work={work!r} must be a top-level function of a module (not a lambda, a local function "
            "or a partial): worker processes import it by name",
            name="work",
            value=work,
            expected=expected,
        )
    name = f"{module}:{qualname}"
    try:
        found = resolve(name)
    except (ImportError, AttributeError) as exc:
        raise InputError(
            f"work={work!r}: {name} cannot be imported ({exc})", name="work", value=work, expected=expected
        ) from None
    if found is not work:
        raise InputError(
            f"work={work!r}: {name} is another object; give the module-level function itself",
            name="work",
            value=work,
            expected=expected,
        )
    return name


def resolve(name: str) -> Any:
    """The object named ``module:qualname``."""
    module, _, qualname = name.partition(":")
    obj: Any = importlib.import_module(module)
    for part in qualname.split("."):
        obj = getattr(obj, part)
    return obj


def check_importable(work: Work, name: str) -> None:
    """Refuse a worker function that worker processes cannot import (defined in a REPL or notebook),
    and a main script they cannot run again (read from stdin).

    Raises:
        gpm.InputError: naming the remedy.
    """
    main = sys.modules.get("__main__")
    main_file = getattr(main, "__file__", None)
    if main_file and getattr(main, "__spec__", None) is None and not os.path.isfile(main_file):
        # multiprocessing's worker processes run the main script again from its path
        raise InputError(
            f"this program's main script {main_file!r} is not a file (a script read from stdin?), which "
            "local worker processes would run again: save it to a .py file, or run with workers=1",
            name="work",
            value=main_file,
            expected="a main script that is a file",
        )
    if work.__module__ == "__main__" and not main_file:
        raise InputError(
            f"work={name} is defined in an interactive session (REPL, notebook), which worker processes "
            "cannot import: move it to a .py module, or run with workers=1",
            name="work",
            value=name,
            expected="a function of a .py module",
        )
