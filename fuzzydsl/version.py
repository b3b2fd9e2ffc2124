"""The one version number of fuzzydsl (pyproject.toml reads it; a leaf module, so that any
layer can name it without importing the package above it)."""

__version__ = "0.1.0"
