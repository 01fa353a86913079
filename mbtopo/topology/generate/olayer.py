"""The O-layer option: a ring of body-fitted points offset from each element's wall vertices."""

from __future__ import annotations

import numpy as np

from ...errors import TopologyError
from ...geometry.domain import Domain
from ...geometry.validate import find_intersections

__all__ = ["o_layer_rings"]


def o_layer_rings(domain: Domain, loop_s: list[np.ndarray], bh: np.ndarray, bpts: np.ndarray
                  ) -> tuple[list[tuple[np.ndarray, int]], list[np.ndarray]]:
    """Offset rings (one point per wall vertex) and the hole polygons they bound.

    Each wall vertex moves into the domain along the bisector of its two side normals by
    0.5 times its block size (at most 0.5 times the distance to any other loop's vertex).

    Raises
    ------
    TopologyError
        A ring self-intersects or meets another loop or ring even at an eighth of the offset.
    """
    rings: list[tuple[np.ndarray, int]] = []
    offs = np.concatenate([[0], np.cumsum([len(s) for s in loop_s])])
    for li in range(1, len(domain.loops)):
        lp = domain.loops[li]
        q = lp.point_at(loop_s[li])
        h = bh[offs[li]:offs[li + 1]]
        other = np.vstack([bpts[:offs[li]], bpts[offs[li + 1]:]])
        dmin = np.hypot(other[None, :, 0] - q[:, None, 0], other[None, :, 1] - q[:, None, 1]).min(axis=1)
        t_in = q - np.roll(q, 1, axis=0)
        t_out = np.roll(q, -1, axis=0) - q
        # the domain is left of the loop: the left normal of each side points into it
        n1 = np.column_stack([-t_in[:, 1], t_in[:, 0]])
        n2 = np.column_stack([-t_out[:, 1], t_out[:, 0]])
        n1 /= np.hypot(*n1.T)[:, None]
        n2 /= np.hypot(*n2.T)[:, None]
        nb = n1 + n2
        nn = np.hypot(*nb.T)
        small = nn < 1e-6
        nb[small] = (t_in[small] / np.hypot(*t_in[small].T)[:, None] - t_out[small] / np.hypot(*t_out[small].T)[:, None])
        nb /= np.hypot(*nb.T)[:, None]
        d = np.minimum(0.5 * h, 0.5 * dmin)
        for _ in range(4):
            ring = q + d[:, None] * nb
            loops = [lp2.points for lp2 in domain.loops] + [r for r, _ in rings] + [ring]
            try:
                bad = find_intersections(loops)
            except Exception:
                bad = [1]
            if not bad:
                break
            d = 0.5 * d
        else:
            raise TopologyError(f"generate: the O-layer round element {lp.name!r} intersects itself or "
                                f"another loop even at 1/8 of the offset")
        rings.append((ring, li))
    return rings, [r for r, _ in rings]
