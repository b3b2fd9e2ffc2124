"""What an evaluation returns: ``Evaluation``, a dict output name → value with the firing
strengths and the no-rule flags beside it.

It sits below the model and every evaluator (numpy only), so that ``System.evaluate`` can name
its return type without importing the engine that computes it.
"""

from __future__ import annotations

from typing import Mapping, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: One output's value: a float for an all-scalar input, else an array of the inputs' shape.
Value = Union[float, NDArray[np.float64]]
#: What an evaluator takes: input name → a number or an array of numbers (broadcast together).
Inputs = Mapping[str, ArrayLike]


class Evaluation(dict[str, Value]):
    """Output name → value (a plain ``dict`` of them), plus

    ``firing``    firing strength of every rule, shape (*input_shape, n_rules), rule order as in
                  ``system.rules`` (weights applied); only when evaluated with ``firing=True``
    ``fallback``  output name → bool (array): True where no rule fired and the output took its
                  default (or the middle of its range when it declares none)
    """

    def __init__(self, outputs: Mapping[str, Value], firing: NDArray[np.float64] | None = None,
                 fallback: Mapping[str, bool | NDArray[np.bool_]] | None = None) -> None:
        super().__init__(outputs)
        self._firing = firing
        self.fallback: dict[str, bool | NDArray[np.bool_]] = dict(fallback or {})

    @property
    def outputs(self) -> dict[str, Value]:
        """The mapping itself (what the earlier dataclass held as a field)."""
        return self

    @property
    def firing(self) -> NDArray[np.float64]:
        if self._firing is None:
            raise AttributeError("firing strengths are kept only by evaluate(..., firing=True)")
        return self._firing


__all__ = ["Evaluation", "Inputs", "Value"]
