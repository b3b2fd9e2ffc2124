"""The paper's scenarios as a package (``fuzzydsl.data.scenarios``); see ``fuzzydsl.data``."""
