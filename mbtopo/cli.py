"""The ``mbtopo`` command line: one subcommand per stage, files in, files out.

Errors are one clear line on stderr and a non-zero exit code (2 for bad input, 1 otherwise);
``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from ._version import __version__
from .errors import MbtopoError

__all__ = ["main", "command"]

_Handler = Callable[[argparse.Namespace], int]
_COMMANDS: dict[str, tuple[Callable[[argparse.ArgumentParser], None], _Handler, str]] = {}


def command(name: str, help: str) -> Callable[[Callable[[argparse.ArgumentParser], None]], Callable]:
    """Register a subcommand: decorate a function that adds arguments to its parser.

    The decorated function gets an attribute ``run`` to set to the handler.
    """

    def deco(add_args: Callable[[argparse.ArgumentParser], None]) -> Callable:
        def set_run(run: _Handler) -> _Handler:
            _COMMANDS[name] = (add_args, run, help)
            return run

        add_args.run = set_run  # type: ignore[attr-defined]
        return add_args

    return deco


def _load_commands() -> None:
    # Each stage module registers its own subcommands on import.
    from . import _cli_commands  # noqa: F401


def build_parser() -> argparse.ArgumentParser:
    _load_commands()
    parser = argparse.ArgumentParser(
        prog="mbtopo",
        description="Automatic multiblock structured-grid topology generation and processing.")
    parser.add_argument("--version", action="version", version=f"mbtopo {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (add_args, _run, help_text) in sorted(_COMMANDS.items()):
        p = sub.add_parser(name, help=help_text, description=help_text)
        add_args(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.command:
        parser.print_help()
        return 2
    _add, run, _help = _COMMANDS[args.command]
    try:
        return int(run(args) or 0)
    except KeyboardInterrupt:
        print("mbtopo: interrupted", file=sys.stderr)
        return 130
    except MbtopoError as exc:
        if args.debug:
            raise
        print(f"mbtopo {args.command}: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, ValueError) else 1
    except OSError as exc:
        if args.debug:
            raise
        print(f"mbtopo {args.command}: error: {exc}", file=sys.stderr)
        return 1
