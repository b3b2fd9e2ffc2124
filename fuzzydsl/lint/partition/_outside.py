"""Shared by FZ301 and FZ302: how a term behaves beyond its variable's range."""

from __future__ import annotations

import numpy as np

from ...model import Term, Variable
from ..context import Context
from ..evaluate import mu


def outside(var: Variable, term: Term) -> tuple[float, float]:
    """(largest μ beyond the range, where): sampled as far out again as the range is wide, or as
    far as the term's parameters reach."""
    lo, hi = var.low, var.high
    p = np.asarray(term.params, dtype=float)
    reach = max(hi - lo, float(np.max(np.abs(p - (lo + hi) / 2))) if p.size else 0.0)
    left = np.linspace(lo - reach, lo, 2001)[:-1]
    right = np.linspace(hi, hi + reach, 2001)[1:]
    extra = p[(p < lo) | (p > hi)]
    x = np.concatenate([left, right, extra])
    m = mu(term, x)
    k = int(np.argmax(m))
    return float(m[k]), float(x[k])


def misplaced(ctx: Context, var_name: str, k: int) -> tuple[float, float] | None:
    """(μ, x) beyond the range when term k of the variable lies outside it (FZ301), else None.
    The other partition checks leave such a term to FZ301."""
    var = ctx.var(var_name)
    inside = float(ctx.mu(var_name)[k].max())
    if inside >= 0.5:
        return None
    out_mu, out_x = outside(var, var.terms[k])
    if inside <= 0.0 or out_mu >= 0.5:
        return out_mu, out_x
    return None


def flat(ctx: Context, var_name: str, k: int) -> bool:
    """The term has one membership over the whole universe (FZ307)."""
    m = ctx.mu(var_name)[k]
    return float(m.max() - m.min()) < 1e-9
