"""Interval type-2 fuzzy systems (MATLAB's ``mamfistype2`` / ``sugfistype2``).

A term with a lower membership function (``lower_scale``/``lower_lag``, as MATLAB writes them, or
an explicit ``lower=shape(...)``) makes its system interval type-2: every degree is an interval
[lower, upper], rules fire intervals, and each output's interval set is type-reduced
(Karnik-Mendel, EKM, IASC, EIASC) to [yl, yr] and defuzzified to (yl + yr) / 2.

    fou.py      the lower membership function of a term (the footprint of uncertainty)
    reduce.py   type reduction: the four algorithms on sampled interval sets
    engine.py   evaluation, registered with the engine layer by ``fuzzydsl.__init__``
    fis.py      MATLAB ``.fis`` type-2 reading and writing

This package's ``__init__`` imports nothing: the model imports ``type2.fou`` while the model
package is still being built.
"""
