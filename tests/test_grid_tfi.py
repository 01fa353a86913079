"""TFI: bilinear maps exactly, edge nodes exactly, different distributions on opposite sides."""

from __future__ import annotations

import numpy as np
import pytest

from mbtopo.errors import GridError
from mbtopo.grid.distribution import cluster
from mbtopo.grid.tfi import tfi


def _edges(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return x[:, 0], x[-1, :], x[:, -1], x[0, :]


@pytest.mark.parametrize("si,sj", [(np.linspace(0, 1, 9), np.linspace(0, 1, 6)),
                                    (cluster(12, 1e-3), cluster(7, 0.02, 0.05))])
def test_rectangle_product_distribution_is_the_bilinear_map(si: np.ndarray, sj: np.ndarray) -> None:
    # an affine image of the unit square with a product distribution: TFI is exactly the map
    a = np.array([[2.0, 0.5], [-0.3, 1.5]])
    u, v = np.meshgrid(si, sj, indexing="ij")
    exact = np.stack([u, v], -1) @ a.T + [1.0, -2.0]
    x = tfi(*_edges(exact))
    np.testing.assert_allclose(x, exact, rtol=0, atol=1e-13)


def test_bilinear_quad_is_reproduced() -> None:
    p00, p10, p11, p01 = map(np.array, ([0.0, 0], [3.0, 0.2], [2.5, 2.0], [0.2, 1.5]))
    u, v = np.meshgrid(np.linspace(0, 1, 7), np.linspace(0, 1, 5), indexing="ij")
    u3, v3 = u[..., None], v[..., None]
    exact = (1 - u3) * (1 - v3) * p00 + u3 * (1 - v3) * p10 + u3 * v3 * p11 + (1 - u3) * v3 * p01
    # straight edges with uniform nodes: normalised arclength = u, so TFI = bilinear
    np.testing.assert_allclose(tfi(*_edges(exact)), exact, atol=1e-13)


def test_edge_nodes_exact_and_blended_parameters() -> None:
    # bottom clustered to the left, top clustered to the right: interior lines are straight
    # joins of the matching bottom and top nodes (s_ij blends s_B and s_T)
    sb, st = cluster(10, 0.01, None), cluster(10, None, 0.01)
    tl = np.linspace(0, 1, 6)
    bottom = np.column_stack([sb, np.zeros(11)])
    top = np.column_stack([st, np.ones(11)])
    left = np.column_stack([np.zeros(6), tl])
    right = np.column_stack([np.ones(6), tl])
    x = tfi(bottom, right, top, left)
    assert np.array_equal(x[:, 0], bottom) and np.array_equal(x[:, -1], top)
    assert np.array_equal(x[0, :], left) and np.array_equal(x[-1, :], right)
    expect = sb[:, None] + tl[None, :] * (st - sb)[:, None]
    np.testing.assert_allclose(x[..., 0], expect, atol=1e-14)


def test_mismatched_edges_are_rejected() -> None:
    b = np.column_stack([np.linspace(0, 1, 5), np.zeros(5)])
    t = b + [0, 1]
    lft = np.column_stack([np.zeros(3), np.linspace(0, 1, 3)])
    with pytest.raises(GridError, match="top edge has 4 nodes, its opposite edge 5"):
        tfi(b, lft + [1, 0], t[:4], lft)
    with pytest.raises(GridError, match="do not meet at the bottom-right corner"):
        tfi(b, lft + [1.5, 0], t, lft)
