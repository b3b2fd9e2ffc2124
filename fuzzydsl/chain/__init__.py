"""Chained systems: one ``.fz`` file connects fuzzy systems, an output of one feeding inputs of
others (MATLAB's FIS trees).

    >>> from fuzzydsl import chain
    >>> c = chain.load("examples/chains/avoid_nav.fz")        # doctest: +SKIP
    >>> chain.evaluate(c, {"e": 0.3, "d": 1.0, ...})            # doctest: +SKIP

``model`` (the checked ``Chain``), ``load`` (sections, imports, located errors), ``check`` (the
connections: names, units, cycles), ``evaluate`` (the systems in order), ``lut`` and ``c`` (one
table, one C function for the whole chain), ``lint`` (each system and the connections),
``printer`` and ``fmt`` (text), ``fis`` (MATLAB FIS trees as a folder of ``.fis`` files).
"""

from __future__ import annotations

from .evaluation import evaluate, evaluate_all
from .load import is_chain_file, is_chain_text, load, loads
from .model import Chain, ChainInput, ChainOutput, Import, Link, Member, Port

__all__ = ["Chain", "ChainInput", "ChainOutput", "Import", "Link", "Member", "Port", "evaluate",
           "evaluate_all", "is_chain_file", "is_chain_text", "load", "loads"]
