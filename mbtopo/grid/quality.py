"""Grid quality metrics of a MultiBlockGrid (ALGORITHMS.md 6.4 definitions)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .multiblock import MultiBlockGrid, side_slice

__all__ = ["quality", "corner_jacobians", "cell_corner_jacobians", "cell_metrics", "face_metrics",
           "first_layer_heights", "interface_smoothness", "node_orthogonality", "node_orthogonality_deviation",
           "worst_cells", "quality_and_worst_cells"]


def corner_jacobians(block: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Corner Jacobians J_k = e_k x e_(k-1) and corner sines of every cell of a block.

    For cell corners p0..p3 (counter-clockwise) the Jacobian at corner k is the cross product
    of the edge to the next corner with the edge to the previous one; the scaled Jacobian is
    that over the product of the two edge lengths (the sine of the corner angle).

    Returns
    -------
    jac, sine : ndarray, shape (ni-1, nj-1, 4)

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 2.0], [0.0, 1.0], indexing="ij"), axis=-1)
    >>> j, s = corner_jacobians(b)
    >>> j.ravel().tolist(), s.ravel().tolist()
    ([2.0, 2.0, 2.0, 2.0], [1.0, 1.0, 1.0, 1.0])
    """
    return cell_corner_jacobians(np.stack([block[:-1, :-1], block[1:, :-1], block[1:, 1:], block[:-1, 1:]], axis=2))


def cell_corner_jacobians(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`corner_jacobians` of cells given by their corners ``p`` (..., 4, 2),
    counter-clockwise (a sine of -1 where an edge has zero length).

    Examples
    --------
    >>> j, s = cell_corner_jacobians(np.array([[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]]))
    >>> j.tolist(), s.tolist()
    ([[2.0, 2.0, 2.0, 2.0]], [[1.0, 1.0, 1.0, 1.0]])
    """
    nxt = np.roll(p, -1, axis=-2) - p
    prv = np.roll(p, 1, axis=-2) - p
    jac = nxt[..., 0] * prv[..., 1] - nxt[..., 1] * prv[..., 0]
    ln = np.hypot(nxt[..., 0], nxt[..., 1]) * np.hypot(prv[..., 0], prv[..., 1])
    with np.errstate(invalid="ignore", divide="ignore"):
        sine = np.where(ln > 0, jac / ln, -1.0)
    return jac, sine


def node_orthogonality(block: np.ndarray) -> np.ndarray:
    """Angle from r_xi to r_eta at every node, counter-clockwise, in degrees (90 is orthogonal).

    Central differences inside the block, one-sided on its edges. The angle is signed, in
    (-180, 180]: where the grid folds (r_xi x r_eta < 0) it is negative, so ``abs(angle - 90)``
    exceeds 90 there and a folded grid's worst orthogonality is worse than any valid grid's (an
    unsigned angle reads a folded node like a valid one: the same arccos for either side). A
    node with a zero-length difference reads 0.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
    >>> node_orthogonality(b).ravel().tolist()
    [90.0, 90.0, 90.0, 90.0, 90.0, 90.0]
    >>> node_orthogonality(b[:, ::-1]).ravel().tolist()  # the eta direction reversed: folded
    [-90.0, -90.0, -90.0, -90.0, -90.0, -90.0]
    """
    rx = np.gradient(block, axis=0)
    re = np.gradient(block, axis=1)
    dot = (rx * re).sum(-1)
    cross = rx[..., 0] * re[..., 1] - rx[..., 1] * re[..., 0]
    return np.degrees(np.arctan2(cross, dot))


def node_orthogonality_deviation(grid: MultiBlockGrid) -> np.ndarray:
    """Per grid node, the largest ``abs(angle - 90)`` (degrees, :func:`node_orthogonality`) over
    the blocks that hold it: shape ``(n_nodes,)``.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
    >>> node_orthogonality_deviation(MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], [])).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    out = np.zeros(grid.n_nodes)
    for x, ids in zip(grid.blocks, grid.node_ids):
        np.maximum.at(out, ids.ravel(), np.abs(node_orthogonality(x) - 90.0).ravel())
    return out


def cell_metrics(block: np.ndarray) -> dict[str, np.ndarray]:
    """Per-cell metrics of one block: Jacobians, angles, edge aspect ratio, expansion ratios.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 3], [0.0, 1], indexing="ij"), axis=-1)
    >>> m = cell_metrics(b)
    >>> float(m["expansion_i"].max()), float(m["edge_aspect"].max())
    (2.0, 2.0)
    """
    jac, sine = corner_jacobians(block)
    # the corner angle itself (atan2 of cross and dot), which tells 80 from 100 degrees
    p = np.stack([block[:-1, :-1], block[1:, :-1], block[1:, 1:], block[:-1, 1:]], axis=2)
    nxt = np.roll(p, -1, axis=2) - p
    prv = np.roll(p, 1, axis=2) - p
    theta = np.degrees(np.arctan2(jac, (nxt * prv).sum(-1)))
    li = np.hypot(*np.moveaxis(np.diff(block, axis=0), -1, 0))  # (ni-1, nj)
    lj = np.hypot(*np.moveaxis(np.diff(block, axis=1), -1, 0))  # (ni, nj-1)
    edges = np.stack([li[:, :-1], lj[1:, :], li[:, 1:], lj[:-1, :]], axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ei = li[1:] / li[:-1]
        ej = lj[:, 1:] / lj[:, :-1]
        jmax = jac.max(-1)
        return {
            "jacobian": jac.min(-1),
            "scaled_jacobian": sine.min(-1),
            "jacobian_ratio": np.where(jmax > 0, jac.min(-1) / jmax, -1.0),
            "min_angle": theta.min(-1),
            "max_angle": theta.max(-1),
            "equiangle_skewness": np.maximum((theta.max(-1) - 90) / 90, (90 - theta.min(-1)) / 90),
            "edge_aspect": edges.max(-1) / edges.min(-1),
            "expansion_i": np.maximum(ei, 1 / ei) if ei.size else np.ones(0),
            "expansion_j": np.maximum(ej, 1 / ej) if ej.size else np.ones(0),
        }


def face_metrics(grid: MultiBlockGrid) -> dict[str, np.ndarray]:
    """OpenFOAM-style face metrics on the whole grid (faces across interfaces included).

    ``non_orthogonality`` (degrees, internal faces), ``skewness`` (internal and boundary
    faces) and ``aspect_ratio`` (per cell), as defined in ALGORITHMS.md 6.4; in 2-D the face
    area vector of an edge is its outward normal times its length.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
    >>> g = MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], [])
    >>> m = face_metrics(g)
    >>> m["non_orthogonality"].tolist(), m["aspect_ratio"].tolist()
    ([0.0], [1.0, 1.0])
    """
    xy = grid.nodes()
    cells = grid.cells()
    p = xy[cells]  # (nc, 4, 2)
    q = np.roll(p, -1, axis=1)
    # centroids in coordinates relative to each cell's first node: the shoelace sums would
    # otherwise cancel catastrophically for small cells far from the origin
    o = p[:, :1, :]
    pr, qr = p - o, q - o
    cr = pr[..., 0] * qr[..., 1] - qr[..., 0] * pr[..., 1]
    area = 0.5 * cr.sum(1)
    cc = o[:, 0, :] + ((pr + qr) * cr[..., None]).sum(1) / (6.0 * area[:, None])
    a = cells.reshape(-1)
    b = np.roll(cells, -1, axis=1).reshape(-1)
    owner = np.repeat(np.arange(len(cells)), 4)
    e = (q - p).reshape(-1, 2)
    sf = np.column_stack([e[:, 1], -e[:, 0]])  # outward normal x length for a CCW cell
    cf = 0.5 * (p + q).reshape(-1, 2)
    key = np.minimum(a, b) * (grid.n_nodes + 1) + np.maximum(a, b)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    first = np.concatenate([[True], ks[1:] != ks[:-1]])
    grp = np.cumsum(first) - 1
    cnt = np.bincount(grp)
    # internal faces: groups of two half-edges; the first is the owner's
    pair = np.flatnonzero(cnt[grp] == 2)
    own_he = order[pair[first[pair]]]
    nei_he = order[pair[~first[pair]]]
    o = owner[own_he]
    n = owner[nei_he]
    s = sf[own_he]
    d = cc[n] - cc[o]
    with np.errstate(invalid="ignore", divide="ignore"):
        cosang = (d * s).sum(1) / (np.hypot(*d.T) * np.hypot(*s.T))
    nonortho = np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0)))

    def skew(face_c: np.ndarray, own_c: np.ndarray, dvec: np.ndarray, s_f: np.ndarray,
             ends: tuple[np.ndarray, np.ndarray], frac: float) -> np.ndarray:
        cpf = face_c - own_c
        with np.errstate(invalid="ignore", divide="ignore"):
            lam = (s_f * cpf).sum(1) / (s_f * dvec).sum(1)
            sv = cpf - lam[:, None] * dvec
            nsv = np.hypot(*sv.T)
            hat = sv / np.where(nsv > 0, nsv, 1.0)[:, None]
            fd = frac * np.hypot(*dvec.T)
            for pt in ends:
                fd = np.maximum(fd, np.abs((hat * (pt - face_c)).sum(1)))
            return nsv / fd

    ends_int = (p.reshape(-1, 2)[own_he], q.reshape(-1, 2)[own_he])
    sk_int = skew(cf[own_he], cc[o], d, s, ends_int, 0.2)
    bnd = order[np.flatnonzero(cnt[grp] == 1)]
    ob = owner[bnd]
    sb = sf[bnd]
    with np.errstate(invalid="ignore", divide="ignore"):
        dn = ((sb * (cf[bnd] - cc[ob])).sum(1) / (sb * sb).sum(1))[:, None] * sb
    sk_bnd = skew(cf[bnd], cc[ob], dn, sb, (p.reshape(-1, 2)[bnd], q.reshape(-1, 2)[bnd]), 0.4)
    sx = np.abs(sf[:, 0]).reshape(-1, 4).sum(1)
    sy = np.abs(sf[:, 1]).reshape(-1, 4).sum(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ar = np.maximum(sx, sy) / np.minimum(sx, sy)
    return {"non_orthogonality": nonortho, "skewness": np.concatenate([sk_int, sk_bnd]),
            "aspect_ratio": ar, "area": area,
            # where: the face centres and owner cells in the order of "skewness" (internal faces,
            # those of "non_orthogonality", first), the cell centroids in the order of "aspect_ratio"
            "face_centre": np.concatenate([cf[own_he], cf[bnd]]), "face_owner": np.concatenate([o, ob]),
            "cell_centre": cc}


def _cell_of(grid: MultiBlockGrid, k: int) -> tuple[int, int, int]:
    """Block and (i, j) of global cell ``k`` (the order of :meth:`MultiBlockGrid.cells`)."""
    for b, x in enumerate(grid.blocks):
        n = (x.shape[0] - 1) * (x.shape[1] - 1)
        if k < n:
            return b, k // (x.shape[1] - 1), k % (x.shape[1] - 1)
        k -= n
    raise IndexError(k)


def worst_cells(grid: MultiBlockGrid) -> dict[str, dict[str, Any]]:
    """Where the worst value of each cell and face metric of :func:`quality` is.

    Returns
    -------
    dict
        Per metric (``min_scaled_jacobian``, ``min_angle_deg``, ``max_angle_deg``,
        ``max_edge_aspect_ratio``, ``max_expansion_ratio``, ``max_non_orthogonality_deg``,
        ``max_skewness``, ``max_aspect_ratio``): ``value`` (as :func:`quality` gives it),
        ``block``, ``cell`` (its (i, j) in the block; for the expansion ratio the cell after
        the growing edge, along the grid line) and ``xy`` (the cell's centroid, or the face's
        centre for the face metrics).

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 3, 7], [0.0, 1], indexing="ij"), axis=-1)
    >>> w = worst_cells(MultiBlockGrid([b], [np.arange(8).reshape(4, 2)], [], []))
    >>> w["max_expansion_ratio"]["value"], w["max_expansion_ratio"]["cell"], w["max_edge_aspect_ratio"]["xy"]
    (2.0, [1, 0], [5.0, 0.5])
    """
    return _worst_cells(grid, *_metrics(grid))


def _metrics(grid: MultiBlockGrid) -> tuple[list[dict[str, np.ndarray]], dict[str, np.ndarray]]:
    """:func:`cell_metrics` of every block and :func:`face_metrics`, which :func:`quality` and
    :func:`worst_cells` both read."""
    return [cell_metrics(b) for b in grid.blocks], face_metrics(grid)


def _worst_cells(grid: MultiBlockGrid, cm: list[dict[str, np.ndarray]],
                 fm: dict[str, np.ndarray]) -> dict[str, dict[str, Any]]:
    best: dict[str, dict[str, Any]] = {}

    def offer(key: str, value: float, block: int, i: int, j: int, xy: np.ndarray, low: bool) -> None:
        old = best.get(key)
        if np.isfinite(value) and (old is None or (value < old["value"] if low else value > old["value"])):
            best[key] = {"value": float(value), "block": int(block), "cell": [int(i), int(j)],
                         "xy": [float(xy[0]), float(xy[1])]}

    for b, (x, m) in enumerate(zip(grid.blocks, cm)):
        centre = 0.25 * (x[:-1, :-1] + x[1:, :-1] + x[1:, 1:] + x[:-1, 1:])
        for key, name, low in (("scaled_jacobian", "min_scaled_jacobian", True), ("min_angle", "min_angle_deg", True),
                               ("max_angle", "max_angle_deg", False), ("edge_aspect", "max_edge_aspect_ratio", False)):
            v = m[key]
            if v.size:
                i, j = np.unravel_index(int(np.nanargmin(v) if low else np.nanargmax(v)), v.shape)
                offer(name, v[i, j], b, i, j, centre[i, j], low)
        for key, di in (("expansion_i", (1, 0)), ("expansion_j", (0, 1))):
            v = m[key]  # edge k + 1 over edge k along i (or j): node rows, so clip to a cell
            if v.size:
                i, j = np.unravel_index(int(np.nanargmax(v)), v.shape)
                ci, cj = min(i + di[0], centre.shape[0] - 1), min(j + di[1], centre.shape[1] - 1)
                offer("max_expansion_ratio", v[i, j], b, ci, cj, centre[ci, cj], False)
    for key, name, faces in (("non_orthogonality", "max_non_orthogonality_deg", True),
                             ("skewness", "max_skewness", True), ("aspect_ratio", "max_aspect_ratio", False)):
        v = fm[key]
        if not v.size or not np.isfinite(v).any():
            continue
        k = int(np.nanargmax(v))
        cell = int(fm["face_owner"][k]) if faces else k
        xy = fm["face_centre"][k] if faces else fm["cell_centre"][k]
        b, i, j = _cell_of(grid, cell)
        offer(name, v[k], b, i, j, xy, False)
    return best


def _inner(block: np.ndarray, side: int) -> np.ndarray:
    """The layer of nodes one step inward from a side, in the side's direction."""
    if side == 0:
        return block[:, 1]
    if side == 1:
        return block[-2, :]
    if side == 2:
        return block[::-1, -2]
    return block[1, ::-1]


def first_layer_heights(grid: MultiBlockGrid, kind: str = "wall", *,
                        next_to_vertices: bool = False, normal: bool = False) -> np.ndarray:
    """Distance from each node of the patches of ``kind`` to the next node inward.

    This is the length of the first segment of every grid line that leaves the wall: the
    first-cell height that ``wall_spacing`` asks for. With ``next_to_vertices`` only the two
    patch nodes next to the block vertices at the ends of each patch side (where the corner
    cells' shapes are set by the topology and the spacing rules meet). With ``normal`` the
    distance of the next node from the wall's tangent line at the patch node instead (the
    tangent from the patch's neighbouring nodes: central differences, one-sided at the ends): the
    wall-normal height, which is the segment's length times the sine of its angle to the wall.

    Examples
    --------
    >>> from mbtopo.grid import generate
    >>> from mbtopo.topology.examples import o8_naca0012
    >>> g = generate(o8_naca0012(p=10), wall_spacing=1e-4, max_cells=2000, smooth=False)
    >>> h = first_layer_heights(g)
    >>> bool(np.allclose(h, 1e-4, rtol=1e-4))
    True
    >>> n = sum(p.kind == "wall" for p in g.patches)
    >>> first_layer_heights(g, next_to_vertices=True).shape == (2 * n,)
    True
    >>> bool(np.all(first_layer_heights(g, normal=True) <= h * (1 + 1e-12)))
    True
    """
    out = []
    for p in grid.patches:
        if p.kind != kind:
            continue
        blk = grid.blocks[p.block]
        wall = side_slice(blk, p.side)
        rel = _inner(blk, p.side) - wall
        if normal:
            t = np.gradient(wall, axis=0)
            t /= np.maximum(np.hypot(t[:, 0], t[:, 1]), np.finfo(float).tiny)[:, None]
            h = np.abs(rel[:, 0] * t[:, 1] - rel[:, 1] * t[:, 0])
        else:
            h = np.hypot(rel[:, 0], rel[:, 1])
        out.append(h[[1, -2]] if next_to_vertices else h)
    return np.concatenate(out) if out else np.zeros(0)


def interface_smoothness(grid: MultiBlockGrid) -> tuple[np.ndarray, np.ndarray]:
    """Kink angle (degrees) and spacing ratio max(r, 1/r) of grid lines crossing interfaces.

    Taken at the interface nodes between the two block vertices of every interface.

    Examples
    --------
    >>> from mbtopo.grid import generate
    >>> from mbtopo.topology.examples import two_block_shape
    >>> k, r = interface_smoothness(generate(two_block_shape(p=5, amp=0.0), None, spacing=0.1))
    >>> float(k.max()) < 1e-9, float(r.max()) < 1 + 1e-9
    (True, True)
    """
    kinks, ratios = [], []
    for f in grid.interfaces:
        ba, bb = grid.blocks[f.block_a], grid.blocks[f.block_b]
        x = side_slice(ba, f.side_a)
        ia = _inner(ba, f.side_a)
        ib = _inner(bb, f.side_b)
        if f.reversed:
            ib = ib[::-1]
        u = (ia - x)[1:-1]
        v = (x - ib)[1:-1]
        lu, lv = np.hypot(*u.T), np.hypot(*v.T)
        with np.errstate(invalid="ignore", divide="ignore"):
            c = np.clip((u * v).sum(1) / (lu * lv), -1, 1)
            r = lu / lv
        kinks.append(np.degrees(np.arccos(c)))
        ratios.append(np.maximum(r, 1 / r))
    cat = np.concatenate
    return (cat(kinks) if kinks else np.zeros(0)), (cat(ratios) if ratios else np.zeros(0))


def quality(grid: MultiBlockGrid) -> dict[str, float]:
    """Summary quality of a multiblock grid.

    Returns
    -------
    dict
        ``min_jacobian`` (smallest corner Jacobian J_k of any cell, an area-like quantity; > 0
        means no inverted or degenerate cell), ``min_scaled_jacobian`` (smallest corner sine),
        ``min_jacobian_ratio``, ``max_orthogonality_deg`` (largest |angle(r_xi, r_eta) - 90|
        at any node, the angle signed: above 90 deg where the grid folds; see
        :func:`node_orthogonality`), ``min_angle_deg``/``max_angle_deg`` (cell corners),
        ``max_equiangle_skewness``, ``max_non_orthogonality_deg``/``mean_non_orthogonality_deg``
        (OpenFOAM, internal faces), ``max_skewness`` (OpenFOAM), ``max_aspect_ratio``
        (OpenFOAM), ``max_edge_aspect_ratio``, ``max_expansion_ratio`` (along grid lines inside
        blocks), ``max_interface_kink_deg``, ``max_interface_spacing_ratio``,
        ``min_wall_height``/``max_wall_height`` (first-cell heights along the grid lines leaving
        walls) and ``min_wall_normal_height`` (the least of them measured normal to the wall;
        all three NaN without wall patches; see :func:`first_layer_heights`), and cell, node
        and block counts.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 2], [0.0, 1], indexing="ij"), axis=-1)
    >>> q = quality(MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], []))
    >>> q["min_jacobian"], q["max_orthogonality_deg"], q["max_non_orthogonality_deg"]
    (1.0, 0.0, 0.0)
    """
    return _quality(grid, *_metrics(grid))


def quality_and_worst_cells(grid: MultiBlockGrid) -> tuple[dict[str, float], dict[str, dict[str, Any]]]:
    """:func:`quality` and :func:`worst_cells` together, the cell and face metrics computed once.

    Examples
    --------
    >>> b = np.stack(np.meshgrid([0.0, 1, 3], [0.0, 1], indexing="ij"), axis=-1)
    >>> g = MultiBlockGrid([b], [np.arange(6).reshape(3, 2)], [], [])
    >>> q, w = quality_and_worst_cells(g)
    >>> q["max_expansion_ratio"], w["max_expansion_ratio"], w == worst_cells(g)
    (2.0, {'value': 2.0, 'block': 0, 'cell': [1, 0], 'xy': [2.0, 0.5]}, True)
    """
    cm, fm = _metrics(grid)
    return _quality(grid, cm, fm), _worst_cells(grid, cm, fm)


def _quality(grid: MultiBlockGrid, cm: list[dict[str, np.ndarray]], fm: dict[str, np.ndarray]) -> dict[str, float]:
    def agg(key: str, fn: object) -> float:
        vals = [m[key] for m in cm if m[key].size]
        return float(fn(np.concatenate([v.ravel() for v in vals]))) if vals else float("nan")  # type: ignore[operator]

    orth = max(float(np.abs(node_orthogonality(b) - 90.0).max()) for b in grid.blocks)
    kink, ratio = interface_smoothness(grid)
    no = fm["non_orthogonality"]
    wall = first_layer_heights(grid)
    wall_n = first_layer_heights(grid, normal=True)
    return {
        "n_blocks": float(grid.n_blocks),
        "n_cells": float(grid.n_cells),
        "n_nodes": float(grid.n_nodes),
        "min_jacobian": agg("jacobian", np.min),
        "min_scaled_jacobian": agg("scaled_jacobian", np.min),
        "min_jacobian_ratio": agg("jacobian_ratio", np.min),
        "max_orthogonality_deg": orth,
        "min_angle_deg": agg("min_angle", np.min),
        "max_angle_deg": agg("max_angle", np.max),
        "max_equiangle_skewness": agg("equiangle_skewness", np.max),
        "max_non_orthogonality_deg": float(no.max()) if no.size else 0.0,
        "mean_non_orthogonality_deg": float(no.mean()) if no.size else 0.0,
        "max_skewness": float(fm["skewness"].max()),
        "max_aspect_ratio": float(fm["aspect_ratio"].max()),
        "max_edge_aspect_ratio": agg("edge_aspect", np.max),
        "max_expansion_ratio": max(agg("expansion_i", np.max), agg("expansion_j", np.max)),
        "max_interface_kink_deg": float(kink.max()) if kink.size else 0.0,
        "max_interface_spacing_ratio": float(ratio.max()) if ratio.size else 1.0,
        "min_wall_height": float(wall.min()) if wall.size else float("nan"),
        "max_wall_height": float(wall.max()) if wall.size else float("nan"),
        "min_wall_normal_height": float(wall_n.min()) if wall_n.size else float("nan"),
    }
