"""The paper's rule bases as a package (``fuzzydsl.data.rules``); see ``fuzzydsl.data``."""
