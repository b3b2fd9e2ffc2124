"""What the formats without type-2 terms (FCL, fuzzylite's FLL) do with a type-2 system: refuse
it, at the first term with a lower MF. Writing its upper MFs alone would be a different system
that reads back without a word."""

from __future__ import annotations

from ..interop.common import UnsupportedError
from ..model import System
from .fou import first_type2_term


def refuse_type2(system: System, fmt: str) -> None:
    term = first_type2_term(system)
    if term is not None:
        raise UnsupportedError(f"{fmt} has no interval type-2 terms: '{term.name}' has a lower "
                               "membership function (export to MATLAB .fis keeps it)",
                               term.lower.span if term.lower is not None else term.span)
