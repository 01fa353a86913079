"""The medial graph does not depend on the order CGAL lists its faces in.

CGAL's segment Delaunay graph enumerates its faces and edges in an order that changes from run
to run (handles compared by address). Before the graph was made canonical, the edge samples
followed that order and the automatic topology of an NLR 7301 + flap variant came out in one of
two layouts in fresh processes (2 of 36 runs the other one; docs/batch.md). Here: the raw output
writes every edge from its lexicographically smaller end, and the merged pieces are the same,
array for array, whatever order the raw vertices and edges come in.
"""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo import _core
from mbtopo.demo import bundled_30p30n
from mbtopo.geometry import Domain, box
from mbtopo.medial.extract import flatten
from mbtopo.medial.graph import merge_vertices


@pytest.fixture(scope="module")
def raw() -> dict:
    dom = Domain.from_files(bundled_30p30n(), farfield=box(chords=20), names=["slat", "main", "flap"])
    xy, off = flatten(dom)
    return _core.medial_axis_raw(xy, off, 8, 0.0)


def _shuffled(raw: dict, seed: int) -> dict:
    """The same medial axis with its vertices renumbered and its edges listed in another order."""
    rng = np.random.default_rng(seed)
    nv, ne = len(raw["vertex_radius"]), len(raw["edge_kind"])
    pv = rng.permutation(nv)  # new vertex k is old vertex pv[k]
    new_id = np.empty(nv, np.int64)
    new_id[pv] = np.arange(nv)
    pe = rng.permutation(ne)
    off = raw["edge_offsets"]
    take = np.concatenate([np.arange(off[e], off[e + 1]) for e in pe])
    lengths = off[pe + 1] - off[pe]
    out = dict(raw)
    out.update(vertex_xy=raw["vertex_xy"][pv], vertex_radius=raw["vertex_radius"][pv],
               vertex_touch_xy=raw["vertex_touch_xy"][pv], vertex_site=raw["vertex_site"][pv],
               edge_vertices=new_id[raw["edge_vertices"][pe]], edge_sites=raw["edge_sites"][pe],
               edge_kind=raw["edge_kind"][pe], edge_offsets=np.concatenate([[0], np.cumsum(lengths)]),
               sample_xy=raw["sample_xy"][take], sample_radius=raw["sample_radius"][take])
    return out


def test_every_raw_edge_starts_at_its_smaller_end(raw) -> None:
    v = raw["vertex_xy"]
    a, b = v[raw["edge_vertices"][:, 0]], v[raw["edge_vertices"][:, 1]]
    assert np.all((a[:, 0] < b[:, 0]) | ((a[:, 0] == b[:, 0]) & (a[:, 1] <= b[:, 1])))
    first = raw["sample_xy"][raw["edge_offsets"][:-1]]
    assert np.array_equal(first, a)  # the samples start there too


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_merged_pieces_do_not_depend_on_the_raw_order(raw, seed: int) -> None:
    tol = 1e-9
    ref, other = merge_vertices(raw, tol), merge_vertices(_shuffled(raw, seed), tol)
    for name in ("node_xy", "node_radius", "touch_offsets", "touch_xy", "touch_site", "piece_nodes",
                 "piece_sites", "piece_kind", "piece_offsets", "sample_xy", "sample_radius"):
        assert np.array_equal(getattr(ref, name), getattr(other, name)), name
    assert np.all(np.diff(ref.node_xy[:, 0]) >= 0)  # nodes numbered by position
