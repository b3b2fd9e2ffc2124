"""IEC 61131-7 Fuzzy Control Language (``.fcl``): import and export.

``tokens.py`` splits the text, ``read.py`` reads the blocks (``loads``), ``build.py`` makes
the model of what was read, ``write.py`` is the writer (``dumps``), ``names.py`` the vocabulary.

A function block declares its variables, fuzzifies the inputs, defuzzifies the outputs and holds
rule blocks::

    FUNCTION_BLOCK tipper
    VAR_INPUT  service : REAL; END_VAR
    VAR_OUTPUT tip : REAL; END_VAR
    FUZZIFY service
        RANGE := (0 .. 10);
        TERM poor := (0, 1) (4, 0);
        TERM good := trian 1 5 9;
    END_FUZZIFY
    DEFUZZIFY tip
        RANGE := (0 .. 30);
        TERM cheap := trian 0 5 10;
        METHOD : COG;  DEFAULT := 15;
    END_DEFUZZIFY
    RULEBLOCK rules
        AND : MIN;  ACT : MIN;  ACCU : MAX;
        RULE 1 : IF service IS poor THEN tip IS cheap WITH 0.5;
    END_RULEBLOCK
    END_FUNCTION_BLOCK

The reader is hand-written (a tokenizer with positions and a recursive-descent parser), so every
error names the line and column in the ``.fcl`` file. It reads the standard and the two dialects
in use: jFuzzyLogic's shaped terms (``trian``, ``trape``, ``gauss``, ``gbell``, ``sigm``) and
fuzzylite's (its term classes ``Triangle`` … ``Linear``, hedges, ``ENABLED``, ``ACCU`` in
``DEFUZZIFY``, rules without ``;``). Keywords are case-insensitive, names are not. Comments:
``(* *)``, ``/* */``, ``//``.

Vocabulary: AND MIN PROD BDIF DPROD/DMIN EPROD HPROD/HAMACHER NMIN/NIPMIN; OR MAX ASUM/PROBOR BSUM
DSUM/DMAX ESUM/EINSTEIN HSUM NMAX/NIPMAX; ACT any of the AND names; ACCU MAX BSUM ASUM/PROBOR SUM
DSUM ESUM HSUM NMAX (NSUM, a normalised sum, is refused); METHOD COG → centroid, COGS →
weighted_average over singletons, COA/BIS → bisector, MM/MOM → mom, LM/SOM → som, RM/LOM → lom,
WTAVG / WTSUM → weighted_average / weighted_sum; a numeric term of an output is a singleton
(Sugeno constant), of an input a ``singleton``. ``DEFAULT := NC`` (keep the previous value) and
``nan`` are LOST; ``AND`` binds tighter than ``OR`` (IEC and fuzzylite; jFuzzyLogic reads a
mixed chain left to right, so the exporter always parenthesises).

Semantics: IEC's COG is the integral, so an imported output takes the exact centroid where the
engine has one (else the language's 101 samples: LOST). FCL says nothing about inputs outside
RANGE; ours clamps (a NOTE when that changes a degree).
"""

from .read import loads
from .write import dumps

__all__ = ["loads", "dumps"]
