"""A MedialGraph as plain JSON-ready data (the ``mbtopo medial --out FILE.json`` format)."""

from __future__ import annotations

from typing import Any

from .graph import MedialGraph

__all__ = ["graph_to_dict"]

FORMAT = "mbtopo-medial-axis/1"


def graph_to_dict(g: MedialGraph) -> dict[str, Any]:
    """Nodes, chains, normals, loops and the pruned chains as lists and numbers.

    Boundary sites are given as ``[loop name, "point" | "segment", index in the loop]``.

    Examples
    --------
    >>> from mbtopo.geometry import Domain, Loop
    >>> from mbtopo.medial import medial_axis
    >>> d = graph_to_dict(medial_axis(Domain(Loop("box", [[0, 0], [2, 0], [2, 1], [0, 1]], kind="outer"))))
    >>> d["format"], len(d["nodes"]), len(d["chains"])
    ('mbtopo-medial-axis/1', 6, 5)
    >>> sorted(tuple(n["touching"][0]["site"]) for n in d["nodes"] if n["degree"] == 1)[:2]
    [('box', 'point', 0), ('box', 'point', 1)]
    """
    def site(s: int) -> list[Any]:
        return list(g.site_location(int(s)))

    nodes = []
    for i in range(g.n_nodes):
        xy, st = g.touching(i)
        nodes.append({"xy": g.node_xy[i].tolist(), "radius": float(g.node_radius[i]), "degree": int(g.node_degree[i]),
                      "touching": [{"xy": p.tolist(), "site": site(s)} for p, s in zip(xy, st)]})
    chains = []
    for c in range(g.n_chains):
        x, r = g.chain(c)
        a, b = g.chain_piece_offsets[c], g.chain_piece_offsets[c + 1]
        chains.append({"nodes": g.chain_nodes[c].tolist(), "xy": x.tolist(), "radius": r.tolist(),
                       "pieces": [{"kind": "parabola" if k else "line", "sites": [site(s) for s in ss]}
                                  for k, ss in zip(g.piece_kind[a:b].tolist(), g.piece_sites[a:b].tolist())]})
    p = g.pruned
    return {
        "format": FORMAT,
        "loops": list(g.loop_names),
        "nodes": nodes,
        "chains": chains,
        "normals": [{"xy": n.tolist(), "vertex": site(v)} for n, v in zip(g.normal_xy, g.normal_vertex)],
        "hole_loops": {name: lp.tolist() for name, lp in zip(g.loop_names[1:], g.loops)},
        "pruned": [{"rule": str(p.rule[i]), "vertex": site(p.boundary_vertex[i]), "angle_deg": float(p.angle_deg[i]),
                    "xy": p.sample_xy[p.sample_offsets[i]:p.sample_offsets[i + 1]].tolist()} for i in range(len(p))],
    }
