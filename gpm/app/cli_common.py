"""The pieces every ``gpm`` subcommand shares (:mod:`gpm.app.commands` and the command modules it
imports): progress on stderr, the one-object JSON output, ``--out DIR``, the controllers' model
options, and the parser of a subcommand with its ``--json`` flag."""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import controllers
import gpm
from gpm.json_values import jsonable

Command = Callable[[argparse.Namespace], int]


def progress(msg: str) -> None:
    """One line of progress on stderr."""
    print(msg, file=sys.stderr, flush=True)


def emit(obj: dict, as_json: bool, text: str) -> None:
    """The result: one JSON object on stdout with ``--json``, else the text."""
    if as_json:
        print(json.dumps(jsonable(obj), allow_nan=False))
    else:
        print(text)


def output_dir(path: str | None) -> Path | None:
    """``--out DIR`` created and checked writable before any work (None: no output).

    Raises:
        gpm.InputError: the path is an existing file, or the directory cannot be created or written.
    """
    if path is None:
        return None
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise gpm.InputError(
            f"--out {str(out)!r} is an existing file, not a directory", name="--out", value=path
        )
    _check_writable(out, out, path, create=True)
    return out


def output_file(path: str, suffixes: tuple[str, ...]) -> Path:
    """``--out FILE`` checked before any work: one of ``suffixes``, not a directory, in a directory
    that exists and can be written.

    Raises:
        gpm.InputError: another suffix, a directory, a missing or unwritable directory.
    """
    out = Path(path)
    if out.suffix.lower() not in suffixes:
        raise gpm.InputError(
            f"--out {str(out)!r} must end in {' or '.join(suffixes)}",
            name="--out",
            value=path,
            expected=suffixes,
        )
    if out.is_dir():
        raise gpm.InputError(f"--out {str(out)!r} is a directory, not a file", name="--out", value=path)
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise gpm.InputError(f"--out {str(out)!r}: its directory does not exist", name="--out", value=path)
    _check_writable(parent, out, path)
    return out


def _check_writable(directory: Path, out: Path, path: str, create: bool = False) -> None:
    """A temporary file can be made in ``directory`` (created first with ``create``), else
    :class:`gpm.InputError` naming ``--out``."""
    try:
        if create:
            directory.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as exc:
        raise gpm.InputError(
            f"--out {str(out)!r} cannot be written: {exc.strerror or exc}", name="--out", value=path
        ) from exc


def nominal_model(args: argparse.Namespace) -> controllers.NominalModel:
    """The controllers' model of ``--perfect-model`` / ``--nominal-*`` (default NOMINAL)."""
    if args.perfect_model:
        return controllers.PERFECT
    factors = {
        k: getattr(args, f"nominal_{k}")
        for k in ("mass", "inertia", "com", "friction")
        if getattr(args, f"nominal_{k}") is not None
    }
    return (
        controllers.NominalModel(**{**controllers.NOMINAL.as_dict(), **factors})
        if factors
        else controllers.NOMINAL
    )


def model_options(p: argparse.ArgumentParser) -> None:
    """``--perfect-model``, ``--nominal-{mass,inertia,com,friction}``, ``--seed``."""
    g = p.add_argument_group("controllers' model (default: controllers.NOMINAL)")
    g.add_argument("--perfect-model", action="store_true", help="controllers use the plant's truth")
    for name, what in (("mass", "link masses"), ("inertia", "link inertias"), ("com", "COM distances")):
        g.add_argument(f"--nominal-{name}", type=float, metavar="F", help=f"factor on the true {what}")
    g.add_argument("--nominal-friction", type=float, metavar="F", help="factor on the true friction (eq 23)")
    p.add_argument("--seed", type=int, default=0, help="seed of every random element (default 0)")


def add_parser(sub: Any, name: str, func: Command, help: str) -> argparse.ArgumentParser:
    """The parser of subcommand ``name`` (with ``--json``), bound to ``func``."""
    p = sub.add_parser(name, help=help, description=help)
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=func)
    return p
