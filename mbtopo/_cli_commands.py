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


@command("domain", "read aerofoil files, build and validate the flow domain, print a summary")
def _domain_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help="aerofoil coordinate files (Selig, Lednicer, x y)")
    p.add_argument("--farfield", default="box:20", metavar="KIND:N",
                   help="far field: box:N, circle:N or c:N, N in overall chords (default box:20)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


@_domain_args.run
def _domain(args: argparse.Namespace) -> int:
    from .geometry import Domain, parse_farfield

    dom = Domain.from_files(args.files, farfield=parse_farfield(args.farfield))
    loops = [{"name": lp.name, "kind": lp.kind, "points": len(lp), "features": [int(f) for f in lp.features],
              "area": lp.area, "bbox": list(lp.bbox), "source": lp.source} for lp in dom.loops]
    if args.json:
        print(json.dumps({"farfield": args.farfield, "area": dom.area, "bbox": list(dom.bbox), "loops": loops}))
    else:
        print(f"domain: {len(dom.elements)} element(s) in far field {args.farfield}, flow area {dom.area:.9g}")
        for d in loops:
            print(f"  {d['name']:24s} {d['kind']:7s} {d['points']:6d} points  {len(d['features']):3d} features "
                  f"(at {d['features'][:6]}{' ...' if len(d['features']) > 6 else ''})  area {d['area']:.6g}")
    return 0
