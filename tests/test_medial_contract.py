"""The C++ chain contraction (``_core.contract_chains``) against its Python reference."""

from __future__ import annotations

import numpy as np
import pytest
from test_medial_cases import outer, real_domain

from mbtopo import _core, constants
from mbtopo.errors import InternalError
from mbtopo.geometry import Domain, Loop
from mbtopo.medial import PruneOptions, flatten
from mbtopo.medial._reference import contract_reference
from mbtopo.medial.graph import RawPieces, contract, merge_vertices
from mbtopo.medial.prune import Boundary, prune_pieces


def _raw_pieces(dom: Domain) -> tuple[RawPieces, float]:
    xy, off = flatten(dom)
    raw = _core.medial_axis_raw(xy, off, constants.MEDIAL_SAMPLES_PER_EDGE, 0.0)
    tol = constants.MEDIAL_MERGE_REL * dom.diagonal
    return merge_vertices(raw, tol), tol


def _disc_with_hole() -> Domain:
    t = np.linspace(0, 2 * np.pi, 33)[:-1]
    hole = Loop("hole", np.c_[2 + 0.3 * np.cos(t), 0.5 + 0.3 * np.sin(t)])
    return Domain(outer([[0, 0], [4, 0], [4, 1], [0, 1]]), [hole])


CASES = {
    "30p30n": lambda: real_domain("30p30n"),
    "nlr7301": lambda: real_domain("nlr7301"),
    "square": lambda: Domain(outer([[0, 0], [1, 0], [1, 1], [0, 1]])),
    "channel_with_hole": _disc_with_hole,
}


def _same(a, b) -> None:
    for name in ("nodes", "piece_offsets", "pieces", "reversed", "degree"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and np.array_equal(x, y), name


@pytest.mark.parametrize("name", sorted(CASES))
def test_contract_matches_the_reference(name: str) -> None:
    dom = CASES[name]()
    rp, tol = _raw_pieces(dom)
    masks = [np.ones(len(rp.piece_kind), bool)]
    # The pieces left after pruning (with closed loops when the leaves are gone), and random subsets.
    xy, off = flatten(dom)
    masks.append(prune_pieces(rp, Boundary.from_loops(xy, off), PruneOptions(), tol, dom.diagonal)[0])
    rng = np.random.default_rng(7)
    masks += [rng.random(len(rp.piece_kind)) < p for p in (0.95, 0.7, 0.3)]
    for alive in masks:
        got, want = contract(rp, alive), contract_reference(rp, alive)
        assert len(want.nodes) > 0 or not alive.any()
        _same(got, want)


def test_contract_covers_every_live_piece_once() -> None:
    rp, _ = _raw_pieces(real_domain("30p30n"))
    alive = np.random.default_rng(3).random(len(rp.piece_kind)) < 0.8
    ch = contract(rp, alive)
    assert sorted(ch.pieces.tolist()) == np.flatnonzero(alive).tolist()
    # Consecutive pieces of a chain share a node, and the walk ends where the chain says.
    for c in range(len(ch.nodes)):
        js = ch.pieces[ch.piece_offsets[c]:ch.piece_offsets[c + 1]]
        rev = ch.reversed[ch.piece_offsets[c]:ch.piece_offsets[c + 1]]
        ends = np.where(rev[:, None], rp.piece_nodes[js][:, ::-1], rp.piece_nodes[js])
        assert ends[0, 0] == ch.nodes[c, 0] and ends[-1, 1] == ch.nodes[c, 1]
        assert np.array_equal(ends[1:, 0], ends[:-1, 1])


def test_contract_rejects_a_node_out_of_range() -> None:
    with pytest.raises(InternalError, match="out of range"):
        _core.contract_chains(np.array([[0, 5]], dtype=np.int64), np.ones(1, np.uint8), 3)
