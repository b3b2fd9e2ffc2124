"""Evaluating a chain: its systems in order, each with the reference engine, each output handed
to the inputs it feeds.

A value handed from one system to the next is clamped into the next input's range when that
input clamps (the engine would clamp it too, but warn on every call; ``fuzzyc lint`` reports an
output range that the next input does not cover as FZ601 once, statically). Where the next input
says ``out_of_range error`` the value goes through unchanged and the engine refuses it, as it
would refuse it from a caller. The chain's own inputs reach their systems exactly as given, so
they are clamped, warned about or refused as a one-system call would.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..errors import FuzzyNameError, did_you_mean
from ..evaluation import Evaluation
from ..model import System, Variable
from .model import Chain

__all__ = ["evaluate", "evaluate_all", "clamps", "run"]


def clamps(system: System, var: Variable) -> bool:
    """Whether the engine clamps this input (rather than refusing a value outside its range)."""
    return (var.out_of_range or system.settings.out_of_range or "clamp") == "clamp"


def evaluate_all(chain: Chain, inputs: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """Every member's outputs (member name → output name → value) at the given chain inputs
    (floats, or arrays broadcast together)."""
    return {name: dict(ev) for name, ev in run(chain, inputs).items()}


def run(chain: Chain, inputs: Mapping[str, Any], *, firing: bool = False
        ) -> dict[str, Evaluation]:
    """Every member's ``Evaluation`` (outputs, no-rule flags; firing strengths with
    ``firing``), members in evaluation order."""
    _check_names(chain, inputs)
    arrays: dict[str, Any] = dict(inputs)
    if any(np.ndim(v) for v in inputs.values()):  # one shape for every member's outputs
        keys = list(inputs)
        arrays = dict(zip(keys, np.broadcast_arrays(*(np.asarray(inputs[k], dtype=float)
                                                      for k in keys))))
    feeds: dict[tuple[str, str], tuple[str, ...]] = {}
    for ci in chain.inputs:
        for t in ci.targets:
            feeds[(t.system, t.variable)] = ("input", ci.name)
    for link in chain.links:
        for t in link.targets:
            feeds[(t.system, t.variable)] = ("link", link.source.system, link.source.variable)
    values: dict[str, Evaluation] = {}
    for name in chain.order:
        system = chain.systems[name]
        given: dict[str, Any] = {}
        for var in system.inputs:
            src = feeds[(name, var.name)]
            if src[0] == "input":
                given[var.name] = arrays[src[1]]
                continue
            x = values[src[1]][src[2]]
            if clamps(system, var):
                x = np.clip(x, var.low, var.high)
                x = float(x) if np.ndim(x) == 0 else x
            given[var.name] = x
        values[name] = system.evaluate(given, firing=firing)
    return values


def evaluate(chain: Chain, inputs: Mapping[str, Any]) -> dict[str, Any]:
    """The chain's outputs (name → float for scalar inputs, else arrays of the broadcast
    shape)."""
    values = evaluate_all(chain, inputs)
    return {o.name: values[o.source.system][o.source.variable] for o in chain.outputs}


def _check_names(chain: Chain, inputs: Mapping[str, Any]) -> None:
    names = chain.input_names
    for k in inputs:
        if k not in names:
            raise FuzzyNameError(f"'{k}' is not an input of chain {chain.name}; its inputs are "
                                 f"{', '.join(names)}", chain.name_span, path=chain.path,
                                 hint=did_you_mean(k, names))
    missing = [n for n in names if n not in inputs]
    if missing:
        raise FuzzyNameError(f"chain {chain.name} needs input{'s' if len(missing) > 1 else ''} "
                             f"{', '.join(missing)}", chain.name_span, path=chain.path)
