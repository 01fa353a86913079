"""Subcommands of the ``mbtopo`` CLI, registered with :func:`mbtopo.cli.command`."""

from __future__ import annotations

import argparse
import json
import os
import sys

from .cli import command


def _geometry_args(p: argparse.ArgumentParser, metavar: str) -> None:
    """The aerofoil files and the far field, as ``domain``, ``medial`` and ``topology`` take them."""
    p.add_argument("files", nargs="+", metavar=metavar, help="aerofoil coordinate files (Selig, Lednicer, x y)")
    p.add_argument("--farfield", default="box:20", metavar="KIND:N",
                   help="far field: box:N, circle:N or c:N, N in overall chords (default box:20)")


def _geometry_domain(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The flow domain of :func:`_geometry_args`' arguments."""
    from .geometry import Domain, parse_farfield

    return Domain.from_files(args.files, farfield=parse_farfield(args.farfield))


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
    _geometry_args(p, "FILE")
    p.add_argument("--json", action="store_true", help="print one JSON object")


@_domain_args.run
def _domain(args: argparse.Namespace) -> int:
    dom = _geometry_domain(args)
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


@command("check", "validate a topology JSON file or a grid (.npz) and print its summary (exit 0 valid, "
                  "1 invalid, 2 unreadable)")
def _check_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="topology file (mbtopo-topology JSON) or grid (.npz, from mbtopo grid)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--histograms", metavar="OUT", default=None,
                   help="grid only: also draw histograms of its quality metrics to this PNG/SVG file")


def _check_grid(args: argparse.Namespace) -> int:
    """``mbtopo check grid.npz``: validity (every corner Jacobian > 0, interfaces coincident to
    1e-12 of the grid's extent) and the quality table of :func:`mbtopo.grid.quality`, with the
    block, cell and place of the worst value of each cell and face metric
    (:func:`mbtopo.grid.quality.worst_cells`)."""
    import numpy as np

    from .errors import ExportError
    from .grid import MultiBlockGrid
    from .grid.quality import corner_jacobians, quality_and_worst_cells

    try:
        g = MultiBlockGrid.load(args.file)
    except ExportError as exc:  # unreadable: exit 2, as for a topology file
        print(f"mbtopo check: error: {exc}", file=sys.stderr)
        return 2
    q, worst = quality_and_worst_cells(g)
    folded = [(b, int((corner_jacobians(x)[0] <= 0).any(axis=-1).sum())) for b, x in enumerate(g.blocks)]
    folded = [(b, n) for b, n in folded if n]
    extent = float(np.ptp(g.nodes(), axis=0).max()) if g.n_nodes else 0.0
    mismatch = g.interface_mismatch()
    matched = mismatch <= 1e-12 * max(extent, 1e-300)
    valid = not folded and matched
    if args.histograms:
        from .grid.plot import plot_quality, save_figure

        save_figure(plot_quality(g), args.histograms)
    if args.json:
        print(json.dumps({"file": str(args.file), "valid": valid, "folded_cells_by_block": dict(folded),
                          "interface_mismatch": mismatch, **q, "worst": worst}))
        return 0 if valid else 1
    print(f"{args.file}: {'valid' if valid else 'INVALID'}: {g.n_blocks} blocks, {g.n_nodes} nodes, "
          f"{g.n_cells} cells, {len(g.interfaces)} interfaces, {len(g.patches)} boundary patches")
    if folded:
        shown = ", ".join(f"block {b}: {n}" for b, n in folded[:8])
        print(f"  folded cells (a corner Jacobian <= 0): {shown}{', ...' if len(folded) > 8 else ''}")
    if not matched:
        print(f"  interfaces do not match: coincident nodes up to {mismatch:.3g} apart")
    for k, v in q.items():
        if k.startswith("n_"):
            continue
        w = worst.get(k)
        at = f"   block {w['block']} cell ({w['cell'][0]}, {w['cell'][1]}) near ({w['xy'][0]:.6g}, {w['xy'][1]:.6g})" if w else ""
        print(f"  {k:30s} {v:<12.6g}{at}".rstrip())
    return 0 if valid else 1


@_check_args.run
def _check(args: argparse.Namespace) -> int:
    from .topology import load
    from .topology.report import check_report

    if str(args.file).lower().endswith(".npz"):
        return _check_grid(args)
    if args.histograms:
        print(f"mbtopo check: error: --histograms: {args.file} is a topology; histograms are drawn for grids "
              "(.npz)", file=sys.stderr)
        return 2
    rep = check_report(load(args.file))
    if args.json:
        print(json.dumps(rep))
    else:
        ang = rep["corner_angles_deg"]
        print(f"{args.file}: {'valid' if rep['valid'] else 'INVALID'}: {rep['n_blocks']} blocks, "
              f"{rep['n_curves']} curves, {rep['n_vertices']} vertices ({rep['n_free_vertices']} free), p = {rep['p']}")
        print(f"  corner angles {ang['min']:.2f} .. {ang['max']:.2f} deg, mean |90 - angle| "
              f"{ang['mean_abs_dev_from_90']:.2f}, max {ang['max_abs_dev_from_90']:.2f}")
        print(f"  valences {rep['valence_histogram']}, chord classes {rep['n_chord_classes']}")
        for key, what, n in (("singularities", "free vertices of valence other than 4", "valence"),
                             ("boundary_singularities", "fixed vertices with other than round(angle/90) blocks",
                              "blocks")):
            items = rep[key]
            if items:
                shown = "; ".join(f"{d['vertex']} at ({d['xy'][0]:.4g}, {d['xy'][1]:.4g}), {n} {d[n]}"
                                  for d in items[:5])
                print(f"  {len(items)} singular: {what} ({shown}{'; ...' if len(items) > 5 else ''})")
        for e in rep["errors"]:
            print(f"  error: {e}")
    return 0 if rep["valid"] else 1


@command("plot", "draw a topology JSON file as PNG or SVG")
def _plot_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="topology file (mbtopo-topology JSON)")
    p.add_argument("-o", "--out", metavar="OUT", help="output .png or .svg (default: FILE with .png)")
    p.add_argument("--before", metavar="FILE0", help="overlay this earlier topology, dashed")
    p.add_argument("--angles", action="store_true", help="label block corner angles")
    p.add_argument("--labels", action="store_true", help="label block, curve and vertex ids")
    p.add_argument("--no-shade", action="store_true", help="do not fill the blocks")
    p.add_argument("--view", metavar="X0,Y0,X1,Y1", help="show only this window")


@_plot_args.run
def _plot(args: argparse.Namespace) -> int:
    from pathlib import Path

    from . import plot
    from .errors import ExportError
    from .topology import load

    topo = load(args.file)
    if args.before:
        fig = plot.overlay(load(args.before), topo)
    else:
        fig = plot.topology(topo, show_angles=args.angles, shade=not args.no_shade, labels=args.labels)
    if args.view:
        try:
            x0, y0, x1, y1 = (float(v) for v in args.view.split(","))
        except ValueError as exc:
            raise ExportError(f"--view {args.view!r}: expected four numbers X0,Y0,X1,Y1") from exc
        fig.axes[0].set_xlim(x0, x1)
        fig.axes[0].set_ylim(y0, y1)
    out = plot.save(fig, args.out or Path(args.file).with_suffix(".png"))
    print(out)
    return 0


@command("demo", "run the main job on the bundled 30P-30N case; results in --out")
def _demo_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="out", metavar="DIR", help="output folder (default: out)")


@_demo_args.run
def _demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    run_demo(args.out)
    return 0


@command("export", "write a grid (.npz) or topology (.json, openfoam only) in a solver format")
def _export_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE", help="grid .npz (from mbtopo grid) or topology .json")
    p.add_argument("--format", required=True,
                   choices=["openfoam", "cgns", "plot3d", "vtk", "su2", "gmsh"],
                   help="openfoam: a .json gives system/blockMeshDict, a .npz constant/polyMesh")
    p.add_argument("--out", required=True, metavar="PATH", help="output file (case folder for openfoam)")
    p.add_argument("--force", action="store_true", help="replace existing output")
    p.add_argument("--cells", type=int, default=None, help="blockMeshDict: cell budget (default 20000)")
    p.add_argument("--wall-spacing", type=float, default=1e-5, help="blockMeshDict: first-cell height")
    p.add_argument("--binary", action="store_true", help="plot3d: Fortran unformatted")
    p.add_argument("--3d", dest="three_d", action="store_true", help="cgns/plot3d: extrude one cell in z")


@_export_args.run
def _export(args: argparse.Namespace) -> int:
    from pathlib import Path

    from . import io
    from .errors import ExportError

    src = Path(args.file)
    if src.suffix == ".json":
        if args.format != "openfoam":
            raise ExportError(f"{src}: a topology exports only as --format openfoam (blockMeshDict); "
                              "generate a grid (.npz) for the other formats")
        from .topology import load

        out = io.write_blockmeshdict(load(src), args.out, cells=args.cells,
                                     wall_spacing=args.wall_spacing, overwrite=args.force)
        print(out)
        return 0
    from .grid import MultiBlockGrid

    grid = MultiBlockGrid.load(src)
    f = args.format
    if f == "openfoam":
        res: object = io.write_polymesh(grid, args.out, overwrite=args.force)
    elif f == "cgns":
        res = io.write_cgns(grid, args.out, three_d=args.three_d, overwrite=args.force)
    elif f == "plot3d":
        res = " ".join(map(str, io.write_plot3d(grid, args.out, binary=args.binary,
                                                three_d=args.three_d, overwrite=args.force)))
    elif f == "vtk":
        res = io.write_vtk(grid, args.out, overwrite=args.force)
    elif f == "su2":
        res = io.write_su2(grid, args.out, overwrite=args.force)
    else:
        res = io.write_gmsh(grid, args.out, overwrite=args.force)
    print(res)
    return 0


@command("grid", "build the multiblock grid of a topology JSON file; print a summary and quality table")
def _grid_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="topology JSON file")
    p.add_argument("--out", required=True, help="grid file to write (.npz)")
    p.add_argument("--wall-spacing", type=float, default=1e-5,
                   help="first-cell height on wall-normal lines (absolute length; default 1e-5)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--max-cells", type=int, default=None, help="total cell budget (default 20000)")
    size.add_argument("--spacing", type=float, default=None, help="target cell size instead of a budget")
    p.add_argument("--count", action="append", default=[], metavar="CURVE=N",
                   help="hard cell count of a curve (repeatable)")
    p.add_argument("--no-smooth", action="store_true", help="TFI only, no elliptic smoothing")
    p.add_argument("--sweeps", type=int, default=500, help="elliptic smoothing sweeps (default 500)")
    p.add_argument("--plot", default=None, help="also draw the grid to this PNG/SVG file")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")


@_grid_args.run
def _grid(args: argparse.Namespace) -> int:
    from .errors import TopologyError
    from .grid import generate, quality
    from .topology import load

    counts = {}
    for item in args.count:
        try:
            c, n = item.split("=")
            counts[int(c)] = int(n)
        except ValueError as exc:
            raise TopologyError(f"--count {item!r}: expected CURVE=N with two whole numbers") from exc
    topo = load(args.file)
    g = generate(topo, wall_spacing=args.wall_spacing if args.wall_spacing > 0 else None,
                 max_cells=args.max_cells, spacing=args.spacing, smooth=not args.no_smooth,
                 counts=counts or None, sweeps=args.sweeps)
    g.save(args.out)
    if args.plot:
        from .grid.plot import plot_grid, save_figure

        save_figure(plot_grid(g), args.plot)
    q = quality(g)
    if args.json:
        print(json.dumps({"out": str(args.out), **q}))
    else:
        print(f"{args.out}: {g.n_blocks} blocks, {g.n_nodes} nodes, {g.n_cells} cells, "
              f"{len(g.interfaces)} interfaces, {len(g.patches)} boundary patches")
        for k, v in q.items():
            if not k.startswith("n_"):
                print(f"  {k:30s} {v:.6g}")
    return 0


@command("medial", "compute the medial axis of aerofoil files in a far field; write JSON or a figure")
def _medial_args(p: argparse.ArgumentParser) -> None:
    _geometry_args(p, "GEOMETRY")
    p.add_argument("--out", required=True, metavar="FILE", help="output .json (the graph) or .png/.svg/.pdf (a figure)")
    p.add_argument("--no-prune", action="store_true", help="keep every medial edge (no artefact pruning)")
    p.add_argument("--samples", type=int, default=None, metavar="N", help="samples per Voronoi piece (default 9)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output file")


@_medial_args.run
def _medial(args: argparse.Namespace) -> int:
    from pathlib import Path

    from . import constants
    from ._atomic import atomic_write_text
    from .errors import ExportError
    from .medial import medial_axis, save_plot
    from .medial.export import graph_to_dict

    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in (".json", ".png", ".svg", ".pdf"):
        raise ExportError(f"--out {args.out}: unknown output type {suffix or '(none)'!r}; use .json, .png, .svg or .pdf")
    dom = _geometry_domain(args)
    g = medial_axis(dom, prune=not args.no_prune,
                    samples_per_edge=constants.MEDIAL_SAMPLES_PER_EDGE if args.samples is None else args.samples)
    if suffix == ".json":
        atomic_write_text(out, json.dumps(graph_to_dict(g)), overwrite=args.force)
    else:
        save_plot(g, dom, out, overwrite=args.force, pruned=not args.no_prune)
    print(f"medial axis: {g.n_nodes} nodes ({len(g.branch_points)} branch points, {len(g.leaves)} leaves), "
          f"{g.n_chains} chains, {len(g.normal_xy)} reflex normals, {len(g.pruned)} pruned -> {out}")
    return 0


@command("process", "minimise the topology cost C_t = kv Cv + ks Cs + ke Ce (paper §2.3-2.4)")
def _process_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="topology JSON file (mbtopo-topology format)")
    p.add_argument("--out", required=True, metavar="FILE", help="processed topology JSON to write")
    p.add_argument("--method", choices=["lbfgs", "random", "anneal"], default="lbfgs")
    p.add_argument("--kv", type=float, default=0.001, help="corner-angle weight (default 0.001)")
    p.add_argument("--ks", type=float, default=1.0, help="shape-following weight (default 1)")
    p.add_argument("--ke", type=float, default=0.001, help="block-expansion weight (default 0.001)")
    p.add_argument("--degrees", action="store_true", help="measure C_v in degrees instead of radians")
    p.add_argument("--expansion", choices=["paper", "log"], default="log",
                   help="form of C_e: log^2(l/l_o) (default) or the paper's")
    p.add_argument("--normalise-cs", action="store_true", help="scale C_s to the paper's p = 10")
    p.add_argument("--trials-per-curve", type=int, default=None, metavar="N",
                   help="random/anneal: N trials per interior curve (default 15000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the kernel's PRNG (default 0)")
    p.add_argument("--p", type=int, default=None, metavar="P",
                   help="resample every curve to P points first (default: the file's p)")
    p.add_argument("--outer-iterations", type=int, default=10, metavar="N",
                   help="lbfgs: refreshes of the lagged scales (default 10)")
    p.add_argument("--inner-iterations", type=int, default=400, metavar="N",
                   help="lbfgs: iterations between refreshes (default 400; 1 x 100 is a quick run)")
    p.add_argument("--slide", action="store_true",
                   help="let wall and far-field vertices slide along their loops (slide_boundary=True; "
                        "default: the paper's fixed boundary)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


@_process_args.run
def _process(args: argparse.Namespace) -> int:
    from .pipeline import _bar
    from .process import Weights, optimise
    from .process.optimise import DEFAULT_TRIALS_PER_CURVE
    from .topology import load

    topo = load(args.file)
    if args.p is not None:
        topo = topo.with_p(args.p)
    w = Weights(kv=args.kv, ks=args.ks, ke=args.ke, angle_unit="deg" if args.degrees else "rad",
                expansion=args.expansion, normalise_cs=args.normalise_cs)
    n_int = int(topo.kernel_arrays()["curve_interior"].sum())
    n = DEFAULT_TRIALS_PER_CURVE if args.trials_per_curve is None else args.trials_per_curve
    # the bar's total: the trials of random/anneal, the iteration cap of L-BFGS
    total = args.outer_iterations * args.inner_iterations if args.method == "lbfgs" else n * max(n_int, 1)
    with _bar(total, f"processing ({args.method})", not args.no_progress,
              unit="iteration" if args.method == "lbfgs" else "trial") as bar:
        def shown(trials: int, accepted: int, c: float) -> bool:
            bar.n = min(trials, total)
            bar.set_postfix(C_t=f"{c:.4g}", refresh=True)
            return True

        res = optimise(topo, w, method=args.method, seed=args.seed, trials_per_curve=args.trials_per_curve,
                       progress=shown, outer_iterations=args.outer_iterations,
                       inner_iterations=args.inner_iterations, slide_boundary=args.slide)
    out = res.topology.save(args.out)
    print(res.table())
    print(out)
    return 0


@command("batch", "run a sweep of cases (sweep TOML) locally or on a Dask cluster; resumable")
def _batch_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("sweep", metavar="SWEEP.toml", help="sweep file (see docs/batch.md)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (cases/ and results.csv)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, metavar="N",
                   help="local worker processes (default: the number of cores; 1 = in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786")


@_batch_args.run
def _batch(args: argparse.Namespace) -> int:
    from .batch import load_sweep, run_sweep

    sweep = load_sweep(args.sweep)

    def show(done: int, total: int, row: dict) -> None:
        print(f"[{done}/{total}] {row.get('case_id', '?')} {row.get('status', '?')} {row.get('error', '')}".rstrip(),
              flush=True)

    s = run_sweep(sweep, args.out, workers=args.workers, scheduler=args.scheduler, progress=show)
    print(f"{s.n_cases} cases: {s.n_ok} ok, {s.n_failed} failed, {s.n_skipped} skipped ({s.seconds:.1f} s) -> "
          f"{s.results_csv}")
    return 0 if s.n_failed == 0 else 1


@command("run", "run a TOML case file: geometry, topology, processing, grid, exports; files in --out")
def _run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", metavar="CASE.toml", help="case file (docs/case-files.md)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


@_run_args.run
def _run(args: argparse.Namespace) -> int:
    from .pipeline import run_case

    run_case(args.case, args.out, progress=not args.no_progress)
    return 0


@command("gallery", "run the paper's gallery cases; writes DIR/index.html and DIR/results.json")
def _gallery_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--quick", action="store_true", help="reduced N (a tenth of the paper's)")
    p.add_argument("--case", action="append", default=None, metavar="NAME", help="run only this case (repeatable)")


@_gallery_args.run
def _gallery(args: argparse.Namespace) -> int:
    from .gallery import run_gallery

    run_gallery(args.out, quick=args.quick, cases=args.case)


@command("topology", "build the automatic initial block topology of aerofoil files in a far field")
def _topology_args(p: argparse.ArgumentParser) -> None:
    _geometry_args(p, "GEOMETRY")
    p.add_argument("--out", required=True, metavar="FILE", help="topology JSON to write")
    p.add_argument("--report", default=None, metavar="FILE", help="also write a JSON report (blocks, valences, angles)")
    p.add_argument("-p", "--p", type=int, default=20, dest="p", help="points per curve (default 20; --p as in mbtopo process)")
    p.add_argument("--no-wake", action="store_true", help="no wake cuts from sharp trailing edges")
    p.add_argument("--o-layer", action="store_true", help="one body-fitted layer of blocks round each element")
    p.add_argument("--min-gap-blocks", type=int, default=1, help="minimum triangle layers across gaps (default 1)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")


@_topology_args.run
def _topology(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ._atomic import atomic_write_text
    from .topology import save
    from .topology.generate import generate, topology_report

    from .errors import ExportError

    for f in (args.out, args.report):
        if f and Path(f).exists() and not args.force:
            raise ExportError(f"{f}: already exists; use --force to overwrite")
    dom = _geometry_domain(args)
    topo = generate(dom, p=args.p, wake=not args.no_wake, o_layer=args.o_layer, min_gap_blocks=args.min_gap_blocks)
    save(topo, Path(args.out))
    rep = topology_report(topo)
    if args.report:
        atomic_write_text(Path(args.report), json.dumps(rep, indent=1), overwrite=args.force)
    print(f"topology: {rep['n_blocks']} blocks, {len(rep['singularities'])} singular vertices "
          f"(and {len(rep['boundary_singularities'])} on the boundary), "
          f"valences {rep['valence_histogram']} -> {args.out}")
    return 0
