"""One output of a type-2 system, precomputed: which rules conclude which of its terms, and its
samples with the terms' upper and lower degrees there (Mamdani) or its terms' coefficients
(Sugeno); and how its rules' firing intervals become [yl, yr]. Shared by the engine and the C
generator, so that both sample and order everything alike."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .. import norms
from ..membership import evaluate as membership
from ..model import System, Variable
from .fou import lower_mu
from .reduce import reduce, reduce_unsorted

Array = NDArray[np.float64]
DEFAULT_RESOLUTION = 101  # MATLAB's NumSamplePoints


class OutputPlan:
    """One output: which rules conclude which of its terms, its samples (Mamdani) or its rule
    outputs' coefficients (Sugeno)."""

    def __init__(self, system: System, out: Variable, resolution: int | None) -> None:
        self.name = out.name
        self.sugeno = out.is_sugeno
        self.fallback = out.default if out.default is not None else 0.5 * (out.low + out.high)
        index = {t.name: k for k, t in enumerate(out.terms)}
        pairs = [(r, index[c.term]) for r, rule in enumerate(system.rules)
                 for c in rule.consequents if c.variable == out.name]
        self.rules = np.array([r for r, _ in pairs], dtype=np.intp)
        self.terms = np.array([t for _, t in pairs], dtype=np.intp)
        self.implication = norms.TNORMS[system.settings.implication]
        self.aggregation = norms.AGGREGATIONS[system.settings.aggregation]
        n_in = len(system.inputs)
        if self.sugeno:
            coef = np.zeros((len(out.terms), n_in + 1))
            for k, t in enumerate(out.terms):
                if t.shape == "constant":
                    coef[k, -1] = t.params[0]
                else:
                    coef[k] = t.params
            self.coef = coef
            return
        res = resolution or system.resolution_of(out)
        n = res if isinstance(res, int) else DEFAULT_RESOLUTION
        self.x = np.linspace(out.low, out.high, n)
        self.upper = np.array([membership(t.shape, t.params, self.x) for t in out.terms])
        self.lower = np.array([lower_mu(t, self.x, u) for t, u in zip(out.terms, self.upper)])

    def reduce(self, lo: Array, hi: Array, X: Array, method: str
               ) -> tuple[Array, Array, NDArray[np.bool_]]:
        n = X.shape[1]
        if len(self.rules) == 0:
            nan = np.full(n, np.nan)
            return nan, nan, np.zeros(n, dtype=bool)
        flo, fhi = lo[self.rules], hi[self.rules]
        if self.sugeno:
            c = self.coef[self.terms]
            z = c[:, :-1] @ X + c[:, -1:]
            return reduce_unsorted(z, flo, fhi, method)
        top = np.zeros((len(self.x), n))
        bottom = np.zeros((len(self.x), n))
        for k, t in enumerate(self.terms):
            top = self.aggregation(top, self.implication(fhi[k][None, :], self.upper[t][:, None]))
            bottom = self.aggregation(bottom, self.implication(flo[k][None, :],
                                                               self.lower[t][:, None]))
        return reduce(self.x, bottom, top, method)
