"""The gallery's index page: one self-contained HTML file with relative image links."""

from __future__ import annotations

import html
from typing import Any

__all__ = ["index_html"]


def _fmt(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else html.escape(str(v))


def _table(run: dict[str, Any]) -> str:
    rows = [("C_t", "total"), ("C_v", "cv"), ("C_s", "cs"), ("C_e", "ce")]
    out = ["<table><tr><th>term</th><th>before</th><th>after</th></tr>"]
    for label, key in rows:
        out.append(f"<tr><td>{label}</td><td>{_fmt(run['before'][key])}</td><td>{_fmt(run['after'][key])}</td></tr>")
    for label, key in (("min angle (deg)", "min"), ("max angle (deg)", "max"), ("mean |angle-90|", "mean_abs_dev"),
                       ("max |angle-90|", "max_abs_dev")):
        out.append(f"<tr><td>{label}</td><td>{_fmt(run['angles_before'][key])}</td>"
                   f"<td>{_fmt(run['angles_after'][key])}</td></tr>")
    out.append("</table>")
    return "".join(out)


def index_html(results: dict[str, Any]) -> str:
    """The index page of a gallery run from its ``results.json`` data.

    Examples
    --------
    >>> page = index_html({"quick": True, "cases": [{"name": "x", "title": "X", "paper": "Fig. 1",
    ...     "status": "needs the automatic topology", "paragraph": "p", "runs": []}]})
    >>> "needs the automatic topology" in page and "<html" in page
    True
    """
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>mbtopo gallery</title><style>"
             "body{font-family:sans-serif;max-width:1400px;margin:auto}table{border-collapse:collapse;margin:4px}"
             "td,th{border:1px solid #bbb;padding:2px 6px;font-size:12px}img{max-width:100%}"
             ".run{border-top:1px solid #ddd;padding:6px 0}</style></head><body>",
             "<h1>mbtopo: the paper's gallery</h1>",
             f"<p>{'Quick run (reduced N).' if results.get('quick') else 'Full run (the paper’s N).'} "
             "Every number below was measured in this run.</p><ul>"]
    for c in results["cases"]:
        parts.append(f"<li><a href='#{c['name']}'>{html.escape(c['title'])}</a> ({html.escape(c['paper'])}): "
                     f"{html.escape(c['status'])}</li>")
    parts.append("</ul>")
    for c in results["cases"]:
        parts.append(f"<h2 id='{c['name']}'>{html.escape(c['title'])} <small>({html.escape(c['paper'])})</small></h2>")
        parts.append(f"<p><b>Status:</b> {html.escape(c['status'])}. {html.escape(c.get('paragraph', ''))}</p>")
        for r in c.get("runs", []):
            w = r["weights"]
            parts.append(f"<div class='run'><h4>{html.escape(r['label'])}: {r['method']}, k_v = {w['kv']:g}, "
                         f"k_s = {w['ks']:g}, k_e = {w['ke']:g}, N = {r['trials_per_curve']}; {r['status']}, "
                         f"{r['seconds']:.2f} s, crossings {r['crossings']}</h4>{_table(r)}")
            for f in r.get("figures", []):
                parts.append(f"<img src='{html.escape(c['name'])}/{html.escape(f)}' alt='{html.escape(f)}'>")
            parts.append("</div>")
    parts.append("</body></html>\n")
    return "\n".join(parts)
