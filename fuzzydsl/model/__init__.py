"""The validated, immutable model of a fuzzy system: what a ``.fz`` file means.

Every model carries the ``Span`` it came from so that any later stage (linter, compiler, language
server) can point back at the text. Spans are metadata, not meaning: two models that differ only in
where they were written compare equal (see ``base.Span``), which is what the formatter and the
format converters need to prove they preserve meaning.

Validators sit next to what they check and raise ``FuzzyValueError`` / ``FuzzyNameError`` with the
offending span; the loader adds the file path and text.

    base.py       spans, the frozen base, limits, the vocabulary of names
    variables.py  Term, Variable
    rules.py      Is / Not / And / Or, Consequent, Rule, Table (one rule per cell)
    system.py     Settings, System, the exact-centroid rule, the hook to the engine
"""

from .base import (AGGREGATIONS, ALIASES, DEFUZZIFIERS, HEDGES, MAMDANI_DEFUZZIFIERS,
                   MAX_MAGNITUDE, MAX_NESTING, MAX_RESOLUTION, MIN_RELATIVE_WIDTH, NO_SPAN,
                   OUT_OF_RANGE, SNORMS, SUGENO_DEFUZZIFIERS, TNORMS, TYPE_REDUCTIONS, Frozen, Metadata, Name, Span,
                   SpanMap, canonical, check_resolution, span_of)
from .base import ACTIVATIONS, COMPARISONS, CONSEQUENT_HEDGES, MONOTONIC_SHAPES
from .rules import (And, Cell, Consequent, Expression, Is, Not, Or, Rule, RuleBlock, Table,
                    TableCell, TableRow, propositions)
from .system import (EXACT_AGGREGATIONS, EXACT_IMPLICATIONS, EngineFactory, Evaluator, Findings,
                     Settings, System, exact_obstacle, provide_engine)
from .variables import Term, Variable

__all__ = ["ACTIVATIONS", "COMPARISONS", "CONSEQUENT_HEDGES", "MONOTONIC_SHAPES", "RuleBlock",
           "AGGREGATIONS", "ALIASES", "DEFUZZIFIERS", "EXACT_AGGREGATIONS", "EXACT_IMPLICATIONS",
           "HEDGES", "MAMDANI_DEFUZZIFIERS", "MAX_MAGNITUDE", "MAX_NESTING", "MAX_RESOLUTION",
           "MIN_RELATIVE_WIDTH", "NO_SPAN", "OUT_OF_RANGE", "SNORMS", "SUGENO_DEFUZZIFIERS",
           "TNORMS", "TYPE_REDUCTIONS", "And", "Cell", "Consequent", "EngineFactory", "Evaluator", "Expression",
           "Findings", "Frozen", "Is", "Metadata", "Name", "Not", "Or", "Rule", "Settings", "Span",
           "SpanMap", "System", "Table", "TableCell", "TableRow", "Term", "Variable", "canonical",
           "check_resolution", "exact_obstacle", "propositions", "provide_engine", "span_of"]
