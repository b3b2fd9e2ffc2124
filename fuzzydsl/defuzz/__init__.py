"""Defuzzifiers: sampled (centroid, bisector, mom, som, lom), exact centroids of piecewise-linear
aggregates, and the Takagi-Sugeno weighted average / weighted sum.

Sampling rule (the language's semantics for ``resolution = N``): MATLAB's. The universe is
sampled at ``x_k = linspace(lo, hi, N)`` (both ends included) and the aggregate μ_k = μ(x_k) is
reduced by plain discrete sums:

    centroid  Σ μ_k x_k / Σ μ_k
    bisector  x_k for the first k with Σ_{i≤k} μ_i ≥ ½ Σ μ_i
    mom       mean of the x_k where μ_k = max μ
    som, lom  smallest / largest x_k where μ_k = max μ   (MATLAB's som/lom compare |x|; we do not)

The comparisons (μ_k = max μ, the running sum against half) are the definition's on the exact
values of the doubles involved: where the double aggregate leaves them within rounding,
``ties.py`` decides them in rational arithmetic (0.97 ⊕ 1e-16 is above 0.97 there).

Compared with the integral, the discrete centroid weights the two end samples by a full step
instead of half a step: an O(h) bias, h = (hi − lo)/(N − 1), wherever μ(lo) or μ(hi) > 0.
pyfuzzylite instead uses the midpoint rule on N cells, x_k = lo + (k + ½)(hi − lo)/N (O(h²));
``sample_grid(..., rule="midpoint")`` gives that grid for cross-checks.

Exact centroid: for piecewise-linear terms, implication min or prod and aggregation max or sum,
the aggregate is itself piecewise linear and ∫μ, ∫xμ are computed in closed form per point (see
``ExactMaxMin``, ``ExactMaxProd``, ``ExactSum``). All functions are vectorised over N points;
arrays are laid out (k, N): one row per term/rule/sample, the points along the fast axis.

    sampled.py    the sample grid, the sampled defuzzifiers, the Sugeno ones
    pieces.py     the output terms cut into linear pieces; the band integral over a piece
    exact.py      the exact centroid forms (max-min, max-prod, sum)
    workspace.py  scratch buffers, order-fixed row sums, level scaling
    ties.py       exact decisions of mom/som/lom/bisector where the doubles are within rounding
"""

from .exact import ExactMaxMin, ExactMaxProd, ExactSum
from .pieces import SNAP, Pieces
from .sampled import (SAMPLED, SUGENO, bisector, centroid, lom, mom, sample_grid, som,
                      weighted_average, weighted_sum)
from .workspace import Workspace, level_scale, rowsum

__all__ = ["SAMPLED", "SNAP", "SUGENO", "ExactMaxMin", "ExactMaxProd", "ExactSum", "Pieces",
           "Workspace", "bisector", "centroid", "level_scale", "lom", "mom", "rowsum",
           "sample_grid", "som", "weighted_average", "weighted_sum"]
