"""fuzzylite's FuzzyLite Language (``.fll``): import and export.

``read.py`` is the reader (``loads``; ``lines.py`` the ``key: value`` lines, ``rules.py`` the rule
text), ``write.py`` the writer (``to_fll``, and ``dumps``, which turns its refusals into located
``UnsupportedError`` and lists what FLL says only approximately), ``names.py`` the vocabulary.

Import maps fuzzylite's vocabulary onto the model (the export's name tables, read backwards):

- ``Engine``/``InputVariable``/``OutputVariable``/``RuleBlock`` sections of ``key: value`` lines;
  ``#`` comments (the exporter's ``# fuzzydsl: out_of_range error`` is read back);
- every term class we share (Triangle … Discrete, Constant, Linear); ``Rectangle v v`` is a
  singleton; a trailing height parameter other than 1 is refused (the model has no heights);
  Concave, Arc, Binary, SemiEllipse, Function are refused by name;
- rules ``if … then … [with w]`` with ``and``/``or`` (``and`` binds tighter), parentheses,
  hedges ``not very somewhat extremely seldom any`` (``not`` first only: ``very not T`` has no
  model form); several rule blocks merge when the operators they use agree;
- integral defuzzifiers: at fuzzylite's default resolution (1000, midpoint rule) an output whose
  centroid the engine computes exactly becomes exact (fuzzylite's midpoint sum approximates the
  same integral to ~1e-6 of the range: a NOTE); any other resolution R becomes ``resolution R``,
  which samples R points including both ends (MATLAB's rule) where fuzzylite takes R midpoints:
  a LOST entry (``Engine(system, grid="midpoint")`` reproduces fuzzylite's numbers exactly);
- ``default: nan`` becomes no default (fuzzylite returns nan where no rule fires, fuzzydsl the
  middle of the range: LOST); ``lock-previous: true`` is LOST; ``lock-range: false`` on an input
  is a NOTE when clamping changes a degree (fuzzylite evaluates the raw value);
- Takagi-Sugeno outputs (``WeightedAverage``/``WeightedSum`` over Constant/Linear terms): each
  rule counts once in ours; fuzzylite 8 first merges rules that share a term with the output's
  aggregation (``none`` = sum, as ours) — LOST only when that merging can change a number.
  Tsukamoto outputs are refused.
"""

from .names import (DEFUZZIFIER_NAMES, FUZZYLITE_DEFAULT_RESOLUTION, SHAPE_NAMES, SNORM_NAMES,
                    TNORM_NAMES)
from .read import loads
from .write import FllExportError, dumps, to_fll

__all__ = ["loads", "dumps", "to_fll", "FllExportError", "TNORM_NAMES", "SNORM_NAMES",
           "DEFUZZIFIER_NAMES", "SHAPE_NAMES", "FUZZYLITE_DEFAULT_RESOLUTION"]
