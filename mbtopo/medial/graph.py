"""MedialGraph: the medial axis as nodes (branch points, leaves) joined by chains.

A *piece* is one Voronoi edge (a line or a parabolic arc between two boundary sites); a *chain*
is a maximal run of pieces through nodes of degree 2. The graph is assembled from the raw CGAL
output by merging coincident Voronoi vertices and contracting degree-2 runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from .. import _core

__all__ = ["MedialGraph", "Pruned", "RawPieces"]


@dataclass(frozen=True)
class RawPieces:
    """The raw medial axis with Voronoi vertices merged into nodes (internal form).

    Attributes
    ----------
    node_xy, node_radius : ndarray
        Merged nodes, (m, 2) and (m,).
    touch_offsets, touch_xy, touch_site : ndarray
        Distinct touching points of node ``i``: rows ``touch_offsets[i]:touch_offsets[i+1]``.
    piece_nodes, piece_sites, piece_kind : ndarray
        (p, 2) node ids, (p, 2) boundary sites, (p,) 0 line / 1 parabola.
    piece_offsets, sample_xy, sample_radius : ndarray
        Samples of piece ``j``: rows ``piece_offsets[j]:piece_offsets[j+1]``.
    """

    node_xy: np.ndarray
    node_radius: np.ndarray
    touch_offsets: np.ndarray
    touch_xy: np.ndarray
    touch_site: np.ndarray
    piece_nodes: np.ndarray
    piece_sites: np.ndarray
    piece_kind: np.ndarray
    piece_offsets: np.ndarray
    sample_xy: np.ndarray
    sample_radius: np.ndarray


@dataclass(frozen=True)
class Pruned:
    """Chains removed by pruning, with the rule that removed each.

    Attributes
    ----------
    rule : ndarray of str, (k,)
        ``"angle"`` (leaf at a convex vertex with interior angle >= the threshold) or
        ``"lambda"`` (leaf whose touching points stay closer than lambda).
    boundary_vertex : ndarray of int, (k,)
        Global boundary vertex (point index) at the leaf end of the chain.
    angle_deg : ndarray, (k,)
        Interior angle of that vertex, degrees.
    sample_offsets, sample_xy, sample_radius : ndarray
        Polyline of pruned chain ``i``: rows ``sample_offsets[i]:sample_offsets[i+1]``.
    """

    rule: np.ndarray
    boundary_vertex: np.ndarray
    angle_deg: np.ndarray
    sample_offsets: np.ndarray
    sample_xy: np.ndarray
    sample_radius: np.ndarray

    def __len__(self) -> int:
        return len(self.rule)

    @staticmethod
    def empty() -> Pruned:
        """No pruned chain."""
        return Pruned(np.zeros(0, dtype="<U6"), np.zeros(0, np.int64), np.zeros(0), np.zeros(1, np.int64),
                      np.zeros((0, 2)), np.zeros(0))


@dataclass(frozen=True)
class MedialGraph:
    """The medial axis of a domain as a graph of nodes and chains.

    Boundary sites are numbered over all loops of the domain, outer loop first: with ``n``
    boundary points, site ``k < n`` is point ``k`` and site ``n + k`` is the segment from point
    ``k`` to the next point of its loop. :meth:`site_location` turns a site into a loop name.

    Attributes
    ----------
    node_xy : ndarray, (m, 2)
        Node positions: branch points, leaves (usually convex boundary corners, radius 0) and,
        for a loop without branch point, one anchor node of degree 2.
    node_radius : ndarray, (m,)
        Radius of the maximal disc at each node (distance to the boundary).
    node_degree : ndarray of int, (m,)
        Number of chain ends at each node (a closed chain counts twice).
    touch_offsets, touch_xy, touch_site : ndarray
        Distinct touching points of node ``i`` (the feet of its spokes) and the boundary site
        each lies on: rows ``touch_offsets[i]:touch_offsets[i+1]``.
    chain_nodes : ndarray of int, (c, 2)
        Start and end node of each chain.
    chain_offsets, sample_xy, sample_radius : ndarray
        Sampled polyline of chain ``i`` with the radius at every sample:
        rows ``chain_offsets[i]:chain_offsets[i+1]``, from ``chain_nodes[i, 0]`` to ``[i, 1]``.
    chain_piece_offsets, piece_kind, piece_sites : ndarray
        Pieces of chain ``i`` in order: rows ``chain_piece_offsets[i]:[i+1]`` of ``piece_kind``
        (0 line, 1 parabola) and ``piece_sites`` (the two boundary sites each piece separates).
    normal_xy : ndarray, (q, 2, 2)
        Normals at reflex boundary vertices: from the vertex into the domain, up to the medial axis.
    normal_vertex, normal_segment : ndarray of int, (q,)
        The reflex boundary vertex (point index) and the segment it is normal to (segment index).
    loops : tuple of ndarray
        For every element (hole) of the domain, in domain order, the chains of the closed medial
        loop around it (empty when none was found).
    loop_offsets : ndarray of int
        Boundary point offsets of the domain's loops (outer first), as passed to CGAL.
    loop_names : tuple of str
        Names of the domain's loops, outer first.
    pruned : Pruned
        What pruning removed (empty when unpruned).
    """

    node_xy: np.ndarray
    node_radius: np.ndarray
    node_degree: np.ndarray
    touch_offsets: np.ndarray
    touch_xy: np.ndarray
    touch_site: np.ndarray
    chain_nodes: np.ndarray
    chain_offsets: np.ndarray
    sample_xy: np.ndarray
    sample_radius: np.ndarray
    chain_piece_offsets: np.ndarray
    piece_kind: np.ndarray
    piece_sites: np.ndarray
    normal_xy: np.ndarray
    normal_vertex: np.ndarray
    normal_segment: np.ndarray
    loops: tuple[np.ndarray, ...]
    loop_offsets: np.ndarray
    loop_names: tuple[str, ...]
    pruned: Pruned = field(default_factory=Pruned.empty)

    # --- views -------------------------------------------------------------------------------
    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.node_radius)

    @property
    def n_chains(self) -> int:
        """Number of chains (medial edges between nodes of degree other than 2)."""
        return len(self.chain_nodes)

    @property
    def branch_points(self) -> np.ndarray:
        """Indices of nodes of degree 3 or more."""
        return np.flatnonzero(self.node_degree >= 3)

    @property
    def leaves(self) -> np.ndarray:
        """Indices of nodes of degree 1."""
        return np.flatnonzero(self.node_degree == 1)

    def chain(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Sampled polyline ``(xy (k, 2), radius (k,))`` of chain ``i``."""
        a, b = self.chain_offsets[i], self.chain_offsets[i + 1]
        return self.sample_xy[a:b], self.sample_radius[a:b]

    def touching(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Touching points ``(xy (t, 2), site (t,))`` of node ``i``."""
        a, b = self.touch_offsets[i], self.touch_offsets[i + 1]
        return self.touch_xy[a:b], self.touch_site[a:b]

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """All samples of all chains: ``(points (n, 2), radii (n,))``.

        Examples
        --------
        >>> from mbtopo.geometry import Domain, Loop
        >>> from mbtopo.medial import medial_axis
        >>> g = medial_axis(Domain(Loop("box", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer")))
        >>> pts, r = g.samples()
        >>> pts.shape[1], bool(r.max() <= 0.5 + 1e-12)
        (2, True)
        """
        return self.sample_xy, self.sample_radius

    def site_location(self, site: int) -> tuple[str, str, int]:
        """``(loop name, "point" | "segment", index within the loop)`` of a boundary site."""
        n = int(self.loop_offsets[-1])
        kind = "point" if site < n else "segment"
        k = site if site < n else site - n
        if not 0 <= k < n:
            raise IndexError(f"site {site} out of range 0..{2 * n - 1}")
        li = int(np.searchsorted(self.loop_offsets, k, side="right") - 1)
        return self.loop_names[li], kind, int(k - self.loop_offsets[li])


# --- assembly ---------------------------------------------------------------------------------
def ranges(starts: np.ndarray, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the concatenated ranges ``starts[i]:starts[i] + lengths[i]``, and their offsets.

    Examples
    --------
    >>> idx, off = ranges(np.array([5, 0]), np.array([2, 3]))
    >>> idx.tolist(), off.tolist()
    ([5, 6, 0, 1, 2], [0, 2, 5])
    """
    lengths = np.asarray(lengths, dtype=np.int64)
    off = np.zeros(len(lengths) + 1, np.int64)
    np.cumsum(lengths, out=off[1:])
    idx = np.arange(off[-1], dtype=np.int64) + np.repeat(np.asarray(starts, dtype=np.int64) - off[:-1], lengths)
    return idx, off


def merge_vertices(raw: dict[str, np.ndarray], tol: float) -> RawPieces:
    """Merge raw Voronoi vertices closer than ``tol`` and drop the pieces that collapse."""
    vxy = raw["vertex_xy"]
    nv = len(vxy)
    if nv:
        pairs = cKDTree(vxy).query_pairs(tol, output_type="ndarray")
        adj = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(nv, nv))
        m, label = connected_components(adj, directed=False)
    else:
        m, label = 0, np.zeros(0, np.int64)
    label = label.astype(np.int64)
    count = np.bincount(label, minlength=m).astype(float)
    node_xy = np.zeros((m, 2))
    np.add.at(node_xy, label, vxy)
    node_xy /= np.maximum(count, 1)[:, None]
    node_radius = np.bincount(label, weights=raw["vertex_radius"], minlength=m) / np.maximum(count, 1)
    # Nodes numbered by position: CGAL lists its faces in an order that changes from run to run,
    # and everything after this (pieces, chains, samples) follows the node numbers.
    perm = np.lexsort((node_radius, node_xy[:, 1], node_xy[:, 0]))
    renum = np.empty(m, np.int64)
    renum[perm] = np.arange(m, dtype=np.int64)
    label = renum[label]
    node_xy, node_radius = node_xy[perm], node_radius[perm]

    # Distinct touching points per node; a point site wins over segment feet at the same place.
    t_node = np.repeat(label, 3)
    t_xy = raw["vertex_touch_xy"].reshape(-1, 2)
    t_site = raw["vertex_site"].reshape(-1)
    # Snap to a grid of pitch tol (a pair straddling a cell boundary just stays two points).
    q = np.floor(t_xy / max(tol, np.finfo(float).tiny)).astype(np.int64) if len(t_xy) else np.zeros((0, 2), np.int64)
    order = np.lexsort((t_site, q[:, 1], q[:, 0], t_node))
    t_node, t_xy, t_site, q = t_node[order], t_xy[order], t_site[order], q[order]
    first = np.ones(len(t_node), bool)
    if len(t_node):
        first[1:] = (t_node[1:] != t_node[:-1]) | (q[1:, 0] != q[:-1, 0]) | (q[1:, 1] != q[:-1, 1])
    # Keep each node's points in site order.
    t_node, t_xy, t_site = t_node[first], t_xy[first], t_site[first]
    order = np.lexsort((t_site, t_node))
    t_node, t_xy, t_site = t_node[order], t_xy[order], t_site[order]
    touch_offsets = np.searchsorted(t_node, np.arange(m + 1)).astype(np.int64)

    pn = label[raw["edge_vertices"]] if len(raw["edge_vertices"]) else np.zeros((0, 2), np.int64)
    live = pn[:, 0] != pn[:, 1]
    off = raw["edge_offsets"]
    idx = np.flatnonzero(live)
    # pieces in an order of their own (ends, kind, sites, first sample), not CGAL's
    if len(idx):
        first_xy = raw["sample_xy"][off[idx]]
        es = raw["edge_sites"][idx]
        key = np.lexsort((first_xy[:, 1], first_xy[:, 0], es[:, 1], es[:, 0], raw["edge_kind"][idx],
                          pn[idx, 1], pn[idx, 0]))
        idx = idx[key]
    take, new_off = ranges(off[idx], off[idx + 1] - off[idx])
    return RawPieces(node_xy, node_radius, touch_offsets, t_xy, t_site, pn[idx], raw["edge_sites"][idx],
                     raw["edge_kind"][idx].astype(np.int8), new_off, raw["sample_xy"][take],
                     raw["sample_radius"][take])


@dataclass(frozen=True)
class Chains:
    """Chains of a subset of pieces (internal): node ids refer to RawPieces nodes.

    Chain ``c`` is pieces ``pieces[piece_offsets[c]:piece_offsets[c + 1]]`` in walking order
    from ``nodes[c, 0]`` to ``nodes[c, 1]``; ``reversed`` marks a piece walked from its end node.
    """

    nodes: np.ndarray
    piece_offsets: np.ndarray
    pieces: np.ndarray
    reversed: np.ndarray
    degree: np.ndarray  # live piece ends at every node

    def select(self, cs: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pieces, reversed flags and piece counts of the chains ``cs``, concatenated."""
        cs = np.asarray(cs, dtype=np.int64)
        lengths = self.piece_offsets[cs + 1] - self.piece_offsets[cs]
        take, _ = ranges(self.piece_offsets[cs], lengths)
        return self.pieces[take], self.reversed[take], lengths


def contract(rp: RawPieces, alive: np.ndarray) -> Chains:
    """Walk the live pieces into chains between nodes of degree other than 2 (in C++).

    The rules are those of ``mbtopo/medial_graph.hpp``; :mod:`mbtopo.medial._reference` keeps the
    same walk in Python, as the reference the tests compare against.
    """
    c = _core.contract_chains(rp.piece_nodes, np.ascontiguousarray(alive, dtype=np.uint8), len(rp.node_radius))
    return Chains(c["nodes"], c["piece_offsets"], c["pieces"], c["reversed"].astype(bool), c["degree"])


def chain_samples(rp: RawPieces, pieces: np.ndarray, rev: np.ndarray,
                  offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sample indices (into ``rp.sample_xy``) of chains given as concatenated pieces.

    Chain ``c`` is ``pieces[offsets[c]:offsets[c + 1]]``, ``rev`` marking pieces walked backwards;
    joint samples are not repeated. Returns the concatenated indices and each chain's offsets.
    """
    a, b = rp.piece_offsets[pieces], rp.piece_offsets[pieces + 1]
    skip = np.ones(len(pieces), np.int64)  # a piece after the first drops its first sample
    skip[offsets[:-1][offsets[:-1] < offsets[1:]]] = 0
    t, poff = ranges(np.zeros(len(pieces), np.int64), b - a - skip)  # position within the kept samples
    piece = np.repeat(np.arange(len(pieces)), b - a - skip)
    t += skip[piece]
    # A reversed piece is read from b - 1 down to a.
    idx = np.where(rev[piece], b[piece] - 1 - t, a[piece] + t)
    return idx, poff[offsets]

