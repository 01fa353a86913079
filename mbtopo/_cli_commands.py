"""Subcommands of the ``mbtopo`` CLI, registered with :func:`mbtopo.cli.command`."""

from __future__ import annotations

import argparse
import json

from .cli import command


@command("info", "print how the C++ core was built (CGAL version, compiler, build type)")
def _info_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object")


@_info_args.run
def _info(args: argparse.Namespace) -> int:
    from . import build_info

    info = build_info()
    if args.json:
        print(json.dumps(info))
    else:
        for k, v in info.items():
            print(f"{k:13s} {v}")
    return 0
