"""fuzzydsl: a declarative language for fuzzy rule bases and the fuzzyc compiler.

    >>> import fuzzydsl
    >>> system = fuzzydsl.load("rules/fuzzy_pi.fz")    # also .fis, .fcl, .fll by extension
    >>> print(system.summary())

The paper's rule bases and scenarios ship with the package: ``fuzzydsl.data``.
"""

from .errors import (FuzzyError, FuzzyFileError, FuzzyNameError, FuzzySyntaxError,
                     FuzzyValueError)
from .model import System
from .loading import FuzzyImportWarning, load, loads
from .inputs import FuzzyRangeWarning
from .compile import load_lut
# the layers above the model register themselves with it (System.evaluate, System.compile)
from . import engine as _engine  # noqa: F401,E402
from .compile import native as _native  # noqa: F401,E402
from .type2 import engine as _type2  # noqa: F401,E402  (interval type-2 systems)

from .version import __version__  # noqa: E402

__all__ = ["load", "loads", "load_lut", "System", "FuzzyError", "FuzzySyntaxError", "FuzzyNameError",
           "FuzzyValueError", "FuzzyFileError", "FuzzyRangeWarning", "FuzzyImportWarning",
           "__version__"]
