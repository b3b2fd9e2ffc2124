"""Figures of a rule base: what MATLAB's Fuzzy Logic Toolbox shows, on one page.

* :func:`draw_memberships` — one variable's membership functions, terms labelled, the x axis
  with the variable's name and unit (Sugeno outputs: constants as stems, linear terms as text);
* :func:`draw_surface` — an output over two inputs, the other inputs held fixed, as a filled
  contour with a colour bar (or a 3-D surface on a 3-D axes); :func:`draw_curve` for one input;
* :func:`draw_firing` — at one input point, the rules that fired, strongest first;
* :func:`draw_aggregate` — at that point, a Mamdani output's aggregated set with its
  defuzzified value, or a Sugeno output's rule outputs z_r with their weights w_r.

:func:`figure` puts them all on one matplotlib ``Figure``; :func:`plot_system` also writes it
(png, svg or pdf from the suffix) atomically. Every ``draw_*`` takes an axes, so a notebook can
draw one panel where it likes::

    fig, ax = plt.subplots()
    fuzzydsl.plot.draw_surface(ax, system, "dKp")

The numbers behind the panels come from functions that return plain arrays, so that they can be
checked against the engine: :func:`surface` (one batched engine call for every output),
:func:`aggregated_set` (the curve the engine defuzzifies, rebuilt from the IR and the norms) and
:func:`sugeno_rules`. Figures are made with ``matplotlib.figure.Figure``, never pyplot: no
backend is selected, no display is needed and no global figure list grows.

``data.py`` holds the numbers and the checked requests, ``panels.py`` the ``draw_*`` functions,
``page.py`` the figure and the file.
"""

from .data import (Aggregate, PlotError, SugenoRules, Surface, aggregated_set, fired_rules,
                   point_of, sugeno_rules, surface, surface_inputs)
from .page import KINDS, figure, format_of, plot_system, save
from .panels import (draw_aggregate, draw_curve, draw_firing, draw_memberships, draw_surface, label,
                     rule_label, rule_text)

__all__ = ["KINDS", "Aggregate", "PlotError", "Surface", "SugenoRules", "aggregated_set",
           "draw_aggregate", "draw_curve", "draw_firing", "draw_memberships", "draw_surface",
           "figure", "fired_rules", "format_of", "label", "plot_system", "point_of", "rule_label",
           "rule_text", "save", "sugeno_rules", "surface", "surface_inputs"]
