"""Topology processing: the paper's cost C_t = k_v C_v + k_s C_s + k_e C_e and its minimisers.

Examples
--------
>>> from mbtopo.process import Weights, cost, optimise
>>> from mbtopo.topology.examples import two_block_shape
>>> t = two_block_shape(p=10)
>>> res = optimise(t, Weights(kv=1e-3, ke=0.0), method="lbfgs")
>>> res.final.total < cost(t, Weights(kv=1e-3, ke=0.0)).total
True
"""

from __future__ import annotations

from .cost import CostBreakdown, cost
from .optimise import METHODS, diagnostics, optimise
from .reference import reference_cost
from .result import Result
from .weights import Weights

__all__ = ["Weights", "CostBreakdown", "cost", "optimise", "diagnostics", "Result", "METHODS",
           "reference_cost"]
