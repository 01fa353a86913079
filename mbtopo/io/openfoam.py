"""OpenFOAM ``system/blockMeshDict`` written directly from a (processed) block topology."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._atomic import atomic_write_text
from ..constants import EXTRUDE_THICKNESS_REL
from ..errors import ExportError
from .common import unique_names
from .foamcase import foam_header, prepare_case, write_system_files
from .grading import Section, grading_sections, reverse_sections

if TYPE_CHECKING:
    from ..topology import Topology

__all__ = ["write_blockmeshdict", "blockmeshdict_text", "rejected_blocks"]


def _num(x: float) -> str:
    return repr(float(x))


def _grading(sections: list[Section]) -> str:
    if len(sections) == 1:
        return _num(sections[0][2])
    return "(" + " ".join(f"({_num(a)} {_num(b)} {_num(c)})" for a, b, c in sections) + ")"


def _curve_path(topo: Topology, c: int) -> np.ndarray:
    """The curve's points from v0 to v1: the original loop arc (every loop vertex) if exterior."""
    lp = topo.curve_loop(c)
    if lp is None:
        return np.asarray(topo.points_of(c), dtype=np.float64)
    li, s0, s1 = lp
    arc = topo.domain.loops[li].arc(s0, s1)
    v0, v1 = topo.curve_ends(c)
    a, b = topo.vertices[v0], topo.vertices[v1]
    if np.hypot(*(arc[0] - a)) > np.hypot(*(arc[0] - b)):
        arc = arc[::-1]
    arc = arc.copy()
    arc[0], arc[-1] = a, b  # the vertex itself, bit for bit
    return arc


def _check_blockmesh_edges(topo: Topology) -> None:
    pairs: dict[tuple[int, int], int] = {}
    for c in range(topo.n_curves):
        v0, v1 = topo.curve_ends(c)
        if v0 == v1:
            raise ExportError(f"curve {c} is closed (starts and ends at vertex {v0}); blockMesh "
                              "edges join two different vertices: split the curve with a vertex")
        key = (min(v0, v1), max(v0, v1))
        if key in pairs:
            raise ExportError(f"curves {pairs[key]} and {c} both join vertices {key[0]} and "
                              f"{key[1]}; blockMesh names an edge by its two vertices, so add a "
                              "vertex on one of them")
        pairs[key] = c


def _fan_centre(q: np.ndarray) -> np.ndarray:
    """OpenFOAM's ``face::centre`` of a polygon: triangles about the point mean, weighted by area."""
    c = q.mean(axis=0)
    r = np.roll(q, -1, axis=0)
    a = np.abs((q[:, 0] - c[0]) * (r[:, 1] - c[1]) - (q[:, 1] - c[1]) * (r[:, 0] - c[0]))
    return c if a.sum() <= 1e-300 else (a[:, None] * (q + r + c)).sum(axis=0) / (3.0 * a.sum())


def rejected_blocks(topology: Topology) -> list[int]:
    """The blocks blockMesh would reject for an inward-pointing face ("has inward-pointing faces").

    blockMesh builds each block from its corner hex alone, whatever its curved edges: it takes
    the hex centre of ``cellModel::centre`` (pyramids from the mean of the 8 corners to the 6
    faces, each weighted by its signed volume) and refuses the block if any face's normal points
    towards that centre. For a block extruded in z this is the 2-D test done here: every
    corner-to-corner side must have the centre strictly on its left. A processed block can be
    valid through its curved sides while its corners alone fail it; a convex corner quad
    always passes.

    Examples
    --------
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> rejected_blocks(o8_naca0012(p=5))
    []
    """
    xy = topology.vertices
    bad = []
    for b in range(topology.n_blocks):
        q = xy[np.asarray(topology.blocks[b], dtype=np.int64)]
        r = np.roll(q, -1, axis=0)
        est = q.mean(axis=0)
        # the 4 side pyramids (volume 2/3 t x the triangle est-q-r, centre 3/4 of the side's
        # midpoint + 1/4 est) and the 2 end pyramids (volume 1/3 x area x t/2 each, centre
        # 3/4 of the face centre + 1/4 est); t cancels
        tri = 0.5 * ((q[:, 0] - est[0]) * (r[:, 1] - est[1]) - (q[:, 1] - est[1]) * (r[:, 0] - est[0]))
        vol = np.concatenate([2.0 / 3.0 * tri, [tri.sum() / 3.0]])  # signed, as OpenFOAM sums them
        cen = np.vstack([0.75 * 0.5 * (q + r) + 0.25 * est, 0.75 * _fan_centre(q) + 0.25 * est])
        centre = (vol[:, None] * cen).sum(axis=0) / max(vol.sum(), 1e-300)
        e = r - q
        if not np.all(e[:, 0] * (centre[1] - q[:, 1]) - e[:, 1] * (centre[0] - q[:, 0]) > 0):
            bad.append(b)
    return bad


def _check_block_hexes(topo: Topology) -> None:
    bad = rejected_blocks(topo)
    if bad:
        shown = ", ".join(str(b) for b in bad[:8]) + (f" (and {len(bad) - 8} more)" if len(bad) > 8 else "")
        raise ExportError(f"blocks {shown}: blockMesh would reject them (inward-pointing faces: it builds "
                          "each block from its four corner vertices, and these are too far from a convex "
                          "quad). Write the smoothed grid as a polyMesh instead (mbtopo.io.write_polymesh)")


def blockmeshdict_text(topology: Topology, *, cells: int | None = None, spacing: float | None = None,
                       counts: Mapping[int, int] | None = None, wall_spacing: float | None = 1e-5,
                       thickness: float | None = None, n_min: int = 2) -> str:
    """The text of a 2-D ``blockMeshDict`` for a topology (see :func:`write_blockmeshdict`).

    Examples
    --------
    >>> from mbtopo.topology.examples import two_block_shape
    >>> txt = blockmeshdict_text(two_block_shape(p=5), cells=200, wall_spacing=None)
    >>> txt.count("hex ("), "frontAndBack" in txt
    (2, True)
    """
    from ..grid.intervals import assign_intervals
    from ..grid.spacing import curve_distributions

    topo = topology
    _check_blockmesh_edges(topo)
    _check_block_hexes(topo)
    if spacing is None and cells is None:
        cells = 20_000
    n = assign_intervals(topo, spacing=spacing, max_cells=cells, counts=counts, n_min=n_min,
                         wall_spacing=wall_spacing)
    dists = curve_distributions(topo, n, wall_spacing)
    grades = [grading_sections(d) for d in dists]
    if thickness is None:
        x0, y0, x1, y1 = topo.domain.bbox
        thickness = EXTRUDE_THICKNESS_REL * max(x1 - x0, y1 - y0)
    if not (np.isfinite(thickness) and thickness > 0):
        raise ExportError(f"thickness must be a positive length, got {thickness!r}")
    nv = topo.n_vertices
    xy = topo.vertices
    out = [foam_header("dictionary", "blockMeshDict", "system"), "convertToMeters 1;\n", "vertices\n("]
    for z in (0.0, thickness):
        for k in range(nv):
            out.append(f"    ({_num(xy[k, 0])} {_num(xy[k, 1])} {_num(z)}) // {k + (nv if z else 0)}")
    out.append(");\n\nblocks\n(")
    for b in range(topo.n_blocks):
        cs = [int(v) for v in topo.blocks[b]]
        sides = topo.block_sides(b)
        g = [reverse_sections(grades[c]) if rev else grades[c] for c, rev in sides]
        nx, ny = int(n[sides[0][0]]), int(n[sides[1][0]])
        if int(n[sides[2][0]]) != nx or int(n[sides[3][0]]) != ny:
            raise ExportError(f"block {b}: opposite sides have different cell counts")
        ring = np.vstack([topo.side_points(b, s)[:-1] for s in range(4)])
        area = 0.5 * float(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1]))
        if not area > 0:
            raise ExportError(f"block {b}: corners {cs} are not counter-clockwise (signed area "
                              f"{area:.3g}); blockMesh would make negative-volume cells")
        gx = [g[0], reverse_sections(g[2]), reverse_sections(g[2]), g[0]]
        gy = [reverse_sections(g[3]), g[1], g[1], reverse_sections(g[3])]
        grading = " ".join(_grading(s) for s in gx + gy) + " 1 1 1 1"
        hexv = " ".join(str(v) for v in cs + [v + nv for v in cs])
        out.append(f"    hex ({hexv}) ({nx} {ny} 1) edgeGrading ({grading}) // block {b}")
    out.append(");\n\nedges\n(")
    for c in range(topo.n_curves):
        pts = _curve_path(topo, c)[1:-1]
        if len(pts) == 0:
            continue
        v0, v1 = topo.curve_ends(c)
        for dz, z in ((0, 0.0), (nv, thickness)):
            body = " ".join(f"({_num(x)} {_num(y)} {_num(z)})" for x, y in pts)
            out.append(f"    polyLine {v0 + dz} {v1 + dz} ({body}) // curve {c}")
    out.append(");\n\nboundary\n(")
    loops = topo.domain.loops
    names = unique_names([lp.name for lp in loops])
    faces: dict[int, list[str]] = {}
    for c in range(topo.n_curves):
        lp = topo.curve_loop(c)
        if lp is None:
            continue
        for b, s in topo.curve_blocks(c):
            cs = [int(v) for v in topo.blocks[b]]
            a, e = cs[s], cs[(s + 1) % 4]
            faces.setdefault(lp[0], []).append(f"({a} {e} {e + nv} {a + nv})")
    for li in sorted(faces):
        kind = "wall" if loops[li].kind == "element" else "patch"
        out.append(f"    {names[li]}\n    {{\n        type {kind};\n        faces\n        (")
        out += [f"            {f}" for f in faces[li]]
        out.append("        );\n    }")
    out.append("    frontAndBack\n    {\n        type empty;\n        faces\n        (")
    for b in range(topo.n_blocks):
        a, e, f, h = (int(v) for v in topo.blocks[b])
        out.append(f"            ({a} {h} {f} {e})")
        out.append(f"            ({a + nv} {e + nv} {f + nv} {h + nv})")
    out.append("        );\n    }\n);\n\nmergePatchPairs\n(\n);\n")
    return "\n".join(out)


def write_blockmeshdict(topology: Topology, case_dir: str | os.PathLike[str], *,
                        cells: int | None = None, spacing: float | None = None,
                        counts: Mapping[int, int] | None = None, wall_spacing: float | None = 1e-5,
                        thickness: float | None = None, n_min: int = 2,
                        overwrite: bool = False) -> Path:
    """Write ``case_dir/system/blockMeshDict`` for a topology, extruded one cell in z.

    Vertices are the topology's, at ``z = 0`` and ``z = thickness``; each quad block is a hex
    ``(c0 c1 c2 c3 c0' c1' c2' c3')`` (counter-clockwise corners, so volumes are positive).
    Every curve with inner points becomes a ``polyLine`` on both z planes: exterior curves
    carry every vertex of the original geometry loop between their ends, interior curves
    their processed polyline. Cell counts come from
    :func:`mbtopo.grid.intervals.assign_intervals` with the same ``wall_spacing`` (so
    wall-normal lines get the growth minima the grid stage gives them); each block edge gets a blockMesh
    multi-grading (:func:`mbtopo.io.grading.grading_sections`) built from the same curve
    distributions as :func:`mbtopo.grid.generate`, so the first cell on a wall-normal edge is
    ``wall_spacing``. Patches: one ``wall`` per element loop, the far field as ``patch``,
    ``frontAndBack`` as ``empty``.

    ``system/controlDict``, ``fvSchemes`` and ``fvSolution`` are written when missing (or
    with ``overwrite``), so ``blockMesh`` and ``checkMesh`` run on the case as it is. Each
    file is written atomically; ``blockMeshDict`` last.

    Parameters
    ----------
    topology : Topology
    case_dir : path
        The OpenFOAM case folder; created if missing (its parent must exist).
    cells, spacing, counts, n_min
        Interval assignment: a cell budget, or a target cell size, plus hard counts per curve.
    wall_spacing : float or None
        First-cell height at walls (absolute length); ``None`` for no wall clustering.
    thickness : float, optional
        Extrusion depth (default ``EXTRUDE_THICKNESS_REL`` of the domain's extent).
    overwrite : bool
        Replace an existing ``blockMeshDict`` (and the three system files).

    Returns
    -------
    Path
        The ``blockMeshDict`` written.

    Raises
    ------
    ExportError
        The dictionary exists and ``overwrite`` is false, the case folder cannot be written,
        or the topology has a closed curve or two curves joining the same vertices (blockMesh
        cannot name such edges), or a block blockMesh would reject (:func:`rejected_blocks`).
    TopologyError
        Interval assignment conflicts.

    Examples
    --------
    >>> import tempfile
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = write_blockmeshdict(o8_naca0012(p=10), Path(d) / "case", cells=2000)
    ...     p.relative_to(d).as_posix(), p.read_text().count("polyLine")
    ('case/system/blockMeshDict', 40)
    """
    case = Path(case_dir)
    target = case / "system" / "blockMeshDict"
    if target.exists() and not overwrite:
        raise ExportError(f"{target}: file exists; pass overwrite=True (or --force) to replace it")
    text = blockmeshdict_text(topology, cells=cells, spacing=spacing, counts=counts,
                              wall_spacing=wall_spacing, thickness=thickness, n_min=n_min)
    case = prepare_case(case)
    write_system_files(case, overwrite)
    atomic_write_text(target, text, overwrite=overwrite)
    return target
