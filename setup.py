"""Packages for setuptools; everything else is in pyproject.toml.

``rules/`` and ``examples/scenarios/`` stay the single source of the paper's rule bases and
scenarios in the repository; they are mapped into the wheel (and an editable install) as the data
packages ``fuzzydsl.data.rules`` and ``fuzzydsl.data.scenarios``, which ``fuzzydsl.data`` reads
with ``importlib.resources``. pyproject.toml cannot list found packages and mapped ones together,
hence this file.
"""

from setuptools import find_packages, setup

DATA = {"fuzzydsl.data.rules": "rules", "fuzzydsl.data.scenarios": "examples/scenarios"}

setup(packages=find_packages(include=["fuzzydsl", "fuzzydsl.*"]) + list(DATA), package_dir=DATA)
