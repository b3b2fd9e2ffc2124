"""MATLAB / Octave Fuzzy Logic Toolbox ``.fis`` files: import and export.

``read.py`` is the reader (``loads``), ``write.py`` the writer (``dumps``), ``names.py`` the
vocabulary both share.

A ``.fis`` file is INI-like: ``[System]``, ``[Input1..n]``, ``[Output1..m]`` sections of
``Key=value`` lines, then ``[Rules]``, one index rule per line::

    1 -2 0, 3 1 (0.5) : 1      input1 is MF1 and input2 is not MF2 (input3 unused)
                               then output1 is MF3, output2 is MF1, weight 0.5, connective AND

(connective 1 = AND, 2 = OR; index 0 = the variable takes no part; negative = NOT).

What MATLAB means and the model carries (``evalfis`` semantics, see DESIGN.md):

- centroid, bisector, mom, som, lom sample the output at ``linspace(lo, hi, 101)``: an imported
  Mamdani system gets ``resolution = 101`` (the file has no such field; 101 is evalfis' default);
- where no rule fires the output is the middle of its range: every imported output gets that
  ``default``;
- MATLAB does not clamp inputs (it warns and evaluates the membership functions as they are);
  ours clamps, so an imported input whose terms are not flat beyond the range gets a NOTE.

Membership functions (MATLAB → ours): trimf, trapmf, gaussmf [σ c] → gaussian(c, σ), gauss2mf
[σ1 c1 σ2 c2] → gaussian2(c1, σ1, c2, σ2), gbellmf [a b c] → bell(c, a, b), sigmf [a c] →
sigmoid(c, a), dsigmf / psigmf [a1 c1 a2 c2] → sigmoid_difference / sigmoid_product(c1, a1, a2,
c2) (dsigmf is f1 − f2 in MATLAB and |f1 − f2| in ours: they differ only where a badly ordered
pair makes f2 > f1), smf, zmf, pimf, linsmf [a b] → ramp(a, b), linzmf [a b] → ramp(b, a);
Sugeno outputs: constant [v], linear [c1 … cn c0].

Export writes the same vocabulary back (rectangle as trapmf [s s e e]; points(...) that are a
triangle, trapezoid or ramp as trimf / trapmf / linsmf / linzmf) and refuses, naming the
construct, what a ``.fis`` cannot say: hedges, ``not`` over a compound unless and/or are De Morgan
duals, a rule mixing and/or or testing one input twice, operators outside MATLAB's set, per-output
defuzzifiers, Mamdani and Sugeno outputs in one system, shapes MATLAB lacks (cosine, spike,
singleton, general points). What it can say only approximately (another resolution, a default
other than the middle of the range, som/lom on a range with negative values, where MATLAB
compares |x|) is a LOST entry; the description and units travel as ``%`` comments MATLAB ignores.
"""

from .names import MATLAB_RESOLUTION
from .read import loads
from .write import dumps

__all__ = ["loads", "dumps", "MATLAB_RESOLUTION"]
