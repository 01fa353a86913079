"""Pruning the discretisation artefacts of a polygonised smooth boundary (ALGORITHMS.md 3.8).

A polygon that approximates a smooth convex curve has a medial leaf at every vertex. Two rules,
applied in rounds until nothing changes (all prunable leaves of a round go at once, so a
regular polygon prunes to its centre, whatever the vertex order):

* ``angle``: a leaf chain that ends at a convex boundary vertex whose interior angle is at least
  ``min_angle_deg`` (135 degrees by default) is removed.
* ``lambda`` (optional, after Chazal & Lieutier's lambda-medial axis): a leaf chain that ends at
  any convex boundary vertex is removed when, at every sample, its two touching points are closer
  together than ``lambda_rel`` times the domain's bounding-box diagonal.

A chain whose both ends are leaves is a whole component and is never removed. A node left
without chains by a round (the centre of a disc) stays, as an isolated node of degree 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import constants
from ..errors import MedialAxisError
from .graph import Chains, Pruned, RawPieces, chain_samples, contract

__all__ = ["PruneOptions", "Boundary", "prune_pieces"]


@dataclass(frozen=True)
class PruneOptions:
    """How to prune the medial axis.

    Parameters
    ----------
    min_angle_deg : float
        Leaf chains ending at a convex boundary vertex with at least this interior angle go.
    lambda_rel : float or None
        If given, also remove leaf chains (at any convex vertex) whose two touching points stay
        closer than ``lambda_rel`` times the domain's bounding-box diagonal. Off by default.

    Examples
    --------
    >>> PruneOptions(min_angle_deg=150.0).min_angle_deg
    150.0
    >>> PruneOptions(min_angle_deg=200.0)
    Traceback (most recent call last):
    ...
    mbtopo.errors.MedialAxisError: PruneOptions.min_angle_deg must be in [90, 180), got 200.0
    """

    min_angle_deg: float = constants.MEDIAL_PRUNE_MIN_ANGLE_DEG
    lambda_rel: float | None = None

    def __post_init__(self) -> None:
        if not 90.0 <= float(self.min_angle_deg) < 180.0:
            raise MedialAxisError(f"PruneOptions.min_angle_deg must be in [90, 180), got {self.min_angle_deg}")
        if self.lambda_rel is not None and not float(self.lambda_rel) > 0.0:
            raise MedialAxisError(f"PruneOptions.lambda_rel must be positive or None, got {self.lambda_rel}")


@dataclass(frozen=True)
class Boundary:
    """The domain's boundary points (all loops, outer first) with neighbours and angles."""

    pts: np.ndarray      # (n, 2)
    nxt: np.ndarray      # (n,) next point in its loop
    prv: np.ndarray      # (n,) previous point in its loop
    angle_deg: np.ndarray  # (n,) interior angle seen from the domain, degrees, in (0, 360)

    @staticmethod
    def from_loops(xy: np.ndarray, offsets: np.ndarray) -> Boundary:
        """Neighbours and interior angles of every point of the given loops."""
        n = len(xy)
        idx = np.arange(n)
        start = np.repeat(offsets[:-1], np.diff(offsets))
        end = np.repeat(offsets[1:], np.diff(offsets))
        nxt = np.where(idx + 1 < end, idx + 1, start)
        prv = np.where(idx > start, idx - 1, end - 1)
        e_next, e_prev = xy[nxt] - xy, xy[prv] - xy
        cross = e_next[:, 0] * e_prev[:, 1] - e_next[:, 1] * e_prev[:, 0]
        dot = np.einsum("ij,ij->i", e_next, e_prev)
        ang = np.degrees(np.mod(np.arctan2(cross, dot), 2 * np.pi))
        return Boundary(xy, nxt, prv, ang)

    def feet(self, site: int, x: np.ndarray) -> np.ndarray:
        """Closest points of boundary site ``site`` to the points ``x`` (k, 2)."""
        n = len(self.pts)
        if site < n:
            return np.broadcast_to(self.pts[site], x.shape)
        a, b = self.pts[site - n], self.pts[self.nxt[site - n]]
        d = b - a
        t = np.clip(((x - a) @ d) / (d @ d), 0.0, 1.0)
        return a + t[:, None] * d


def _leaf_vertices(rp: RawPieces, n: int, tol: float) -> list[int]:
    """For every node, the boundary point at it (a leaf of radius ~0: its first point site), or -1."""
    m = len(rp.node_radius)
    node = np.repeat(np.arange(m), np.diff(rp.touch_offsets))
    is_pt = rp.touch_site < n
    out = np.full(m, -1, np.int64)
    # Touching points are in site order per node: the first point site of a node is its smallest.
    first = np.minimum.reduceat(np.where(is_pt, rp.touch_site, n), rp.touch_offsets[:-1]) if len(node) else out
    has = np.zeros(m, bool)
    has[node[is_pt]] = True
    out[has & (rp.node_radius <= tol)] = first[has & (rp.node_radius <= tol)]
    return out.tolist()


def _separation(rp: RawPieces, pieces: np.ndarray, bd: Boundary) -> float:
    """Largest distance between the two touching points over the samples of a chain's pieces."""
    worst = 0.0
    for j in pieces.tolist():
        a, b = rp.piece_offsets[j], rp.piece_offsets[j + 1]
        x = rp.sample_xy[a:b]
        p, q = rp.piece_sites[j]
        d = np.hypot(*(bd.feet(int(p), x) - bd.feet(int(q), x)).T)
        worst = max(worst, float(d.max()))
    return worst


def prune_pieces(rp: RawPieces, bd: Boundary, opts: PruneOptions, tol: float,
                 diagonal: float) -> tuple[np.ndarray, set[int], Chains, Pruned]:
    """Apply the pruning rules in rounds.

    Returns
    -------
    alive : ndarray of bool
        Pieces that remain.
    keep_nodes : set of int
        Nodes left without chains that stay in the graph.
    chains : Chains
        The contracted chains of the remaining pieces.
    pruned : Pruned
        The removed chains, with their rule and boundary vertex.
    """
    n = len(bd.pts)
    leaf_vertex = _leaf_vertices(rp, n, tol)
    angle = bd.angle_deg.tolist()
    alive = np.ones(len(rp.piece_kind), bool)
    keep: set[int] = set()
    rules: list[str] = []
    verts: list[int] = []
    taken: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # pruned chains of each round
    flip: list[bool] = []  # chain walked towards its leaf: its polyline is reversed (leaf first)
    lam = None if opts.lambda_rel is None else float(opts.lambda_rel) * diagonal
    while True:
        ch = contract(rp, alive)
        deg = ch.degree
        leafy = deg[ch.nodes] == 1
        hit: list[int] = []
        # Chains with exactly one leaf end (both leaves: a whole component, kept).
        for c in np.flatnonzero(leafy[:, 0] != leafy[:, 1]).tolist():
            a, b = ch.nodes[c].tolist()
            leaf = a if leafy[c, 0] else b
            k = leaf_vertex[leaf]
            if k < 0 or angle[k] >= 180.0:
                continue
            rule = ""
            if angle[k] >= opts.min_angle_deg:
                rule = "angle"
            elif lam is not None and _separation(rp, ch.pieces[ch.piece_offsets[c]:ch.piece_offsets[c + 1]], bd) < lam:
                rule = "lambda"
            if rule:
                hit.append(c)
                rules.append(rule)
                verts.append(k)
                flip.append(leaf == b)
        if not hit:
            break
        taken.append(ch.select(np.array(hit, dtype=np.int64)))
        alive[taken[-1][0]] = False
        ends = set(ch.nodes[hit].ravel().tolist())
        live_nodes = set(rp.piece_nodes[alive].ravel().tolist())
        for u in ends:
            if u not in live_nodes and leaf_vertex[u] < 0:
                keep.add(u)
    pieces = np.concatenate([t[0] for t in taken]) if taken else np.zeros(0, np.int64)
    rev = np.concatenate([t[1] for t in taken]) if taken else np.zeros(0, bool)
    offsets = np.zeros(len(verts) + 1, np.int64)
    if taken:
        np.cumsum(np.concatenate([t[2] for t in taken]), out=offsets[1:])
    idx, offs = chain_samples(rp, pieces, rev, offsets)
    for i in np.flatnonzero(flip):
        idx[offs[i]:offs[i + 1]] = idx[offs[i]:offs[i + 1]][::-1]
    boundary_vertex = np.array(verts, dtype=np.int64)
    pruned = Pruned(
        rule=np.array(rules, dtype="<U6"), boundary_vertex=boundary_vertex,
        angle_deg=bd.angle_deg[boundary_vertex], sample_offsets=offs,
        sample_xy=rp.sample_xy[idx], sample_radius=rp.sample_radius[idx],
    )
    return alive, keep, ch, pruned
